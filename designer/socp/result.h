// Outcome of the interior-point SOCP solver. Numerical outcomes are statuses, never exceptions.
#pragma once

#include <Eigen/Dense>
#include <string>

namespace scantwin::socp {

enum class Status {
  Solved,            // optimal to feastol/abstol/reltol
  PrimalInfeasible,  // y, z hold a certificate: A'y + G'z = 0, h'z + b'y = -1, z in K*
  DualInfeasible,    // x, s hold a certificate: A x = 0, G x + s = 0, s in K, c'x = -1
  MaxIterations,     // iteration limit reached before any stopping criterion
  NumericalError,    // factorization / step failure before reduced accuracy was reached
  Inaccurate         // reduced-accuracy stop (e.g. unattained infimum, stall); see *_inacc settings
};
const char* to_string(Status status);

struct Result {
  Status status = Status::NumericalError;
  // Primal x (n), equality multipliers y (p), cone multipliers z (m), slacks s (m), in the user's scaling.
  Eigen::VectorXd x, y, z, s;
  double primal_objective = 0.0;  // c'x
  double dual_objective = 0.0;    // -b'y - h'z
  int iterations = 0;
  // Relative residuals as in ECOS (see termination.h):
  double primal_residual = 0.0;   // max(||Ax-b|| / max(1,||b||+||x||), ||Gx+s-h|| / max(1,||h||+||x||+||s||))
  double dual_residual = 0.0;     // ||A'y + G'z + c|| / max(1, ||c|| + ||y|| + ||z||)
  double gap = 0.0;               // s'z
  double relative_gap = 0.0;      // gap / -primal if primal < 0, gap / dual if dual > 0, else +inf
  double solve_time_s = 0.0;      // wall time of solve(), seconds
  // PrimalInfeasible / DualInfeasible: the certificate's residual relative to its objective, in the
  // user's data: max(||A'y + G'z||_inf, dist(z, K)) / -(b'y + h'z) resp. max(||A x||_inf, ||G x + s||_inf,
  // dist(s, K)) / -c'x (+inf if that objective is not negative); dist(u, K) = max(0, -min(u_i,
  // u0 - ||u1||)). 0 for every other status. Computed from the returned vectors (also for a certificate
  // of the presolve), not taken from the iteration.
  double certificate_residual = 0.0;
  int linear_solves = 0;          // KKT solves (3 per iteration + 2 for the initial point)
  int refinement_steps = 0;       // iterative-refinement corrections applied in total

  // One line: status, objective, iterations, time.
  std::string brief_report() const;
  // Multi-line: everything above.
  std::string full_report() const;
};

}  // namespace scantwin::socp
