// Newton (KKT) systems of the interior-point iteration. The unreduced system is
//
//   K [dx; dy; dz] = [rx; ry; rz],   K = [ 0  A'  G'  ]
//                                        [ A  0   0   ]
//                                        [ G  0  -W^2 ]
//
// Backends solve it approximately once (solve_once); KktSystem::solve adds iterative refinement against
// the unreduced K with the exact W (no regularization), which is what makes the late, ill-conditioned
// iterations accurate.
//   * CHOLMOD backend (production): normal equations. dz = W^{-2}(G dx - rz) and
//       [H + dI  A' ] [dx]   [rx + G' W^{-2} rz]      H = sum_k G_k' W_k^{-2} G_k
//       [A      -dI ] [dy] = [ry               ],     (per-cone blocks, O(cone dim) each)
//     factored by CHOLMOD simplicial LDL' (quasidefinite), symbolic analysis once, numeric per iteration.
//   * Sparse KKT backend (general problems, kkt_sparse.cpp): the unreduced K itself, large cones
//     expanded into two extra rows each (W_k^2 = eta^2 (D + u u' - v v'), ECOS's form), static and
//     dynamic regularization, SuiteSparse's LDL in AMD order.
//   * Dense reference backend (tests only): Eigen LU of the full K with the same static regularization.
#pragma once

#include <Eigen/Dense>
#include <memory>

#include "designer/socp/cones.h"
#include "designer/socp/equilibration.h"
#include "designer/socp/settings.h"

namespace scantwin::socp {

class KktBackend {
 public:
  virtual ~KktBackend() = default;
  // Factor the (regularized) system for scaling W. Returns false on numerical failure. W must outlive
  // the solves that follow. rz_next (optional): the z right-hand side of the next solve; a backend may
  // take its reduction in the factorization pass (the CHOLMOD backend does), used by the first solve
  // after factor() whose rz has rz_next's storage. Its contents must not change until that solve.
  bool factor(const NtScaling& W, const VecIn* rz_next = nullptr) {
    W_ = &W;
    return do_factor(W, rz_next);
  }
  // One approximate solve with the current factorization. Returns false if the result is not finite.
  // The m-sized arguments (rz, dz, ez, nz, fz) are Eigen::Ref (they may live in a work arena) and
  // must already have m entries; the n- and p-sized ones are resized as needed.
  virtual bool solve_once(const Eigen::VectorXd& rx, const Eigen::VectorXd& ry, const VecIn& rz, Eigen::VectorXd& dx,
                          Eigen::VectorXd& dy, VecOut dz) = 0;
  // The 4-cone groups of G in the backend's dense vector-lane layout (equilibration.h), or null. Valid
  // while the backend lives.
  virtual const DenseGroups* dense_groups() const { return nullptr; }
  // Trailing columns of the factor held and factored as one dense block (kkt_sparse.cpp), 0 if none.
  virtual int dense_tail_columns() const { return 0; }
  // solve_once and the unreduced residual e = r - K d (exact W, no regularization); err = its inf-norm
  // (+inf if not finite). Backends may fuse the two (default: solve_once, then kkt_residual). A backend
  // may leave ez unwritten when store_ez is false (the CHOLMOD backend does: the caller then needs only
  // err); rz_max (optional) receives ||rz||_inf.
  virtual bool solve_residual(const Eigen::VectorXd& rx, const Eigen::VectorXd& ry, const VecIn& rz,
                              Eigen::VectorXd& dx, Eigen::VectorXd& dy, VecOut dz, Eigen::VectorXd& ex,
                              Eigen::VectorXd& ey, VecOut ez, double& err, bool store_ez = true,
                              double* rz_max = nullptr);
  // One refinement step: c = solve_once(e), n = d + c, f = r - K n, nerr = ||f||_inf. Returns false if
  // the correction solve failed or n is not finite (n, f, nerr unspecified then). fz may be ez's
  // storage (every entry of ez is read before f's entry there is written; e is unspecified after).
  virtual bool correct(const Eigen::VectorXd& rx, const Eigen::VectorXd& ry, const VecIn& rz, const Eigen::VectorXd& ex,
                       const Eigen::VectorXd& ey, const VecIn& ez, const Eigen::VectorXd& dx, const Eigen::VectorXd& dy,
                       const VecIn& dz, Eigen::VectorXd& nx, Eigen::VectorXd& ny, VecOut nz, Eigen::VectorXd& fx,
                       Eigen::VectorXd& fy, VecOut fz, double& nerr);

 protected:
  explicit KktBackend(const ScaledProblem& P) : P_(P) {}
  virtual bool do_factor(const NtScaling& W, const VecIn* rz_next) = 0;
  const ScaledProblem& P_;
  const NtScaling* W_ = nullptr;

 private:
  Eigen::VectorXd cx_, cy_, cz_;  // correction buffers of the default correct()
};

std::unique_ptr<KktBackend> make_cholmod_backend(const ScaledProblem& P, double regularization);
std::unique_ptr<KktBackend> make_sparse_kkt_backend(const ScaledProblem& P, double regularization);
std::unique_ptr<KktBackend> make_dense_backend(const ScaledProblem& P, double regularization);

// Second-order cones of dimension above this are expanded in the full KKT system (two extra rows);
// smaller ones are a dense q x q block of W^2 there (q (q + 1) / 2 entries against 3 q + 2; Clarabel
// also expands above 4).
constexpr int kKktExpandAbove = 32;

// The Newton system for a problem (Settings::kkt_path = Auto): NormalEquations where the normal
// matrix stays small and sparse, FullKkt otherwise (kkt.cpp says what is measured). Never Auto.
KktPath choose_kkt_path(const ScaledProblem& P);

// out = K [dx; dy; dz] with the exact scaling W (outputs must not alias inputs).
void kkt_multiply(const ScaledProblem& P, const NtScaling& W, const Eigen::VectorXd& dx, const Eigen::VectorXd& dy,
                  const Eigen::VectorXd& dz, Eigen::VectorXd& ox, Eigen::VectorXd& oy, Eigen::VectorXd& oz);
// e = [rx; ry; rz] - K [dx; dy; dz] (exact W); returns ||e||_inf (+inf if not finite).
// ez must have m entries.
double kkt_residual(const ScaledProblem& P, const NtScaling& W, const Eigen::VectorXd& rx, const Eigen::VectorXd& ry,
                    const VecIn& rz, const Eigen::VectorXd& dx, const Eigen::VectorXd& dy, const VecIn& dz,
                    Eigen::VectorXd& ex, Eigen::VectorXd& ey, VecOut ez);

class KktSystem {
 public:
  KktSystem(const ScaledProblem& P, KktBackend& backend, int refinement_steps);
  ~KktSystem();
  KktSystem(const KktSystem&) = delete;
  KktSystem& operator=(const KktSystem&) = delete;
  // rz_next: see KktBackend::factor.
  bool factor(const NtScaling& W, const VecIn* rz_next = nullptr) {
    factored_ = true;
    accurate_ = false;
    return backend_.factor(W, rz_next);
  }
  // Solve with iterative refinement; returns false on non-finite output. last_residual() = inf-norm of
  // the unreduced residual of the returned solution relative to 1 + ||rhs||_inf.
  // The first solve after each factor() is always checked against the unreduced system; if its plain
  // solve was already accurate (early, well-conditioned iterations), later solves with the same
  // factorization skip the check. In the late, ill-conditioned iterations every solve is refined.
  // rz and dz have m entries (dz may be a Map into the solver's work arena).
  bool solve(const Eigen::VectorXd& rx, const Eigen::VectorXd& ry, const VecIn& rz, Eigen::VectorXd& dx,
             Eigen::VectorXd& dy, VecOut dz);
  // Same, dz a plain vector (resized to m entries).
  bool solve(const Eigen::VectorXd& rx, const Eigen::VectorXd& ry, const VecIn& rz, Eigen::VectorXd& dx,
             Eigen::VectorXd& dy, Eigen::VectorXd& dz) {
    dz.resize(P_.cones.num_rows);
    return solve(rx, ry, rz, dx, dy, VecOut(dz));
  }
  double last_residual() const { return last_residual_; }
  int total_refinements() const { return total_refinements_; }
  int total_solves() const { return total_solves_; }

 private:
  const ScaledProblem& P_;
  KktBackend& backend_;
  bool factored_ = false;
  int refinement_steps_;
  Eigen::VectorXd ex_, ey_, fx_, fy_, nx_, ny_;  // reused buffers (n- and p-sized)
  // The m-sized ones (ez: the residual, the trial's written over it; nz: the spare z part) in one block
  // from HugePageAllocator (huge_alloc.h: a cold solve's first touch costs a fault per 2 MiB, not per
  // 4 KiB), slots a multiple of 8 doubles apart.
  size_t stride_ = 0, block_ = 0;
  double* block_p_ = nullptr;
  static constexpr int kEz = 0, kNz = 1;
  Eigen::Map<Eigen::VectorXd> slot(int k) const {
    return Eigen::Map<Eigen::VectorXd>(block_p_ + stride_ * static_cast<size_t>(k), P_.cones.num_rows);
  }
  bool accurate_ = false;
  // Whether the last checked solve needed a correction: then the next one keeps its residual (ez) for
  // the correction; otherwise it is not written, and written by solving again if it is needed.
  bool refining_ = false;
  double last_residual_ = 0.0;
  int total_refinements_ = 0;
  int total_solves_ = 0;
};

}  // namespace scantwin::socp
