// Options of the interior-point SOCP solver (designer/socp/solver.h).
// Tolerances are dimensionless: residuals are relative to max(1, ||b||, ||h||, ||c||) as in ECOS.
#pragma once

#include <cstdio>

namespace scantwin::socp {

// Which Newton system the iteration solves (kkt.h):
//   NormalEquations: z eliminated, [G' W^-2 G + dI, A'; A, -dI] (the CCP's shape: few columns, many
//     small cones, so the matrix is (n + p) square and tiny);
//   FullKkt: the sparse quasidefinite KKT system with large cones expanded (ECOS's form);
//   Auto: chosen from the problem's structure (choose_kkt_path, kkt.h).
enum class KktPath { Auto, NormalEquations, FullKkt };

struct Settings {
  // Full-accuracy stop (ECOS-like): primal/dual residual <= feastol and (gap <= abstol or relative gap <= reltol).
  double feastol = 1e-8, abstol = 1e-8, reltol = 1e-8;
  // Reduced-accuracy stop (status Inaccurate) used when the iteration stalls or hits numerical trouble.
  double feastol_inacc = 1e-4, abstol_inacc = 5e-5, reltol_inacc = 5e-5;
  int max_iterations = 100;
  // Maximum iterative-refinement steps against the unreduced KKT system per Newton solve (refinement
  // stops early once the residual is below 1e-13 relative, growing as sqrt(m / 100) for m > 100 cone
  // rows up to 1e-12 (kkt.cpp), or after a step that did not cut it by a factor 6, as in ECOS).
  int refinement_steps = 10;
  // Ruiz equilibration of the data (one scale per cone, so cones stay cones).
  bool equilibrate = true;
  // Static regularization of the quasidefinite normal equations [H + dI, A'; A, -dI].
  double static_regularization = 1e-9;
  // Static regularization of the full KKT system (+d on x, -d on y and z; kkt_sparse.cpp says how it
  // was chosen). Larger than the normal equations': free variables leave an x diagonal of d alone.
  double kkt_static_regularization = 1e-8;
  // The Newton system's form (see KktPath); the dense reference backend ignores it.
  KktPath kkt_path = KktPath::Auto;
  // Use the small dense reference backend (Eigen on the full KKT matrix) instead of CHOLMOD. Tests only.
  bool dense_reference_backend = false;
  // Per-iteration log (it, pcost, dcost, gap, pres, dres, kappa/tau, mu, step, refinement steps so far)
  // to log_file (null: stdout).
  bool verbose = false;
  std::FILE* log_file = nullptr;

  // Throws std::invalid_argument naming the first bad field.
  void validate() const;
};

}  // namespace scantwin::socp
