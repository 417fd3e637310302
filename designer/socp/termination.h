// Residuals, objectives and the ECOS-style stopping rules of the homogeneous self-dual iteration.
// All quantities are measured in the USER's (unequilibrated) units; iterates are in the scaled space.
//   pres = max(||A x^ - b|| / max(1, ||b|| + ||x^||), ||G x^ + s^ - h|| / max(1, ||h|| + ||x^|| + ||s^||)),
//   dres = ||A'y^ + G'z^ + c|| / max(1, ||c|| + ||y^|| + ||z^||),  x^ = x/tau, ... (ECOS's normalization)
//    gap = s^'z^,  relgap = gap/|pcost| (pcost<0) or gap/dcost (dcost>0)
//   optimal: pres, dres <= feastol, (gap <= abstol or relgap <= reltol) and the objectives agree:
//            |pcost - dcost| <= abstol or <= reltol min(|pcost|, |dcost|)
//   primal infeasibility: b'y + h'z < 0 and ||A'y + G'z|| <= tol * (-(b'y + h'z)), kappa > tau
//   dual infeasibility:   c'x < 0 and max(||A x||, ||G x + s||) <= tol * (-c'x), kappa > tau
#pragma once

#include <Eigen/Dense>

#include "designer/socp/equilibration.h"

namespace scantwin::socp {

struct IterateMetrics {
  double pcost = 0, dcost = 0, pres = 0, dres = 0, gap = 0, relgap = 0;
  double hzby = 0, cx = 0;                  // h'z + b'y and c'x (unnormalized, scale invariant)
  double pinf_res = 0, dinf_res = 0;        // infeasibility certificate residuals (inf if not a candidate)
  double tau = 1, kappa = 1, mu = 0;
  // |x'(A'y + G'z + c)| + |y'(A x - b)| of the user-space iterate (x^ = x / tau, ...): how far the dual
  // objective may be from a bound on the optimum (weak duality with residuals: c'x~ >= dcost + r_d'x~
  // for every feasible x~), and the primal objective from the dual's.
  double bound_slack = 0;
};

struct HsdeResiduals {
  // rz lives in storage of m entries given by the owner (the solver's huge-page work arena).
  HsdeResiduals(double* rz_storage, Eigen::Index m) : rz(rz_storage, m) {}
  Eigen::VectorXd rx, ry;  // A'y + G'z + c tau, A x - b tau (scaled space)
  Eigen::Map<Eigen::VectorXd> rz;  // G x + s - h tau
  double rt = 0;               // kappa + c'x + b'y + h'z
  // Sums over the m cone rows, taken in the same pass as rz (used by evaluate_iterate):
  // s'z, h'z, ||s ./ E_G||^2, ||z .* E_G||^2, ||rz ./ E_G||^2, ||(rz + tau h) ./ E_G||^2.
  double sz = 0, hz = 0, s2 = 0, z2 = 0, rz2 = 0, gs2 = 0;
};

struct DataNorms {
  double b = 0, h = 0, c = 0;  // of the user's data (max(1, ||.||) applied by the rules)
};

// groups (optional, KktBackend::dense_groups): rows of these cones are taken 4 cones at a time; their
// sums over rows (G'z and the cone-row sums) are then taken in another order (partial sums per vector
// lane), so pass the same groups wherever results are compared bit for bit.
void hsde_residuals(const ScaledProblem& P, const Eigen::VectorXd& x, const Eigen::VectorXd& y, const VecIn& z,
                    const VecIn& s, double tau, double kappa, HsdeResiduals& r, const DenseGroups* groups = nullptr);

// A step of the cone variables: z = z0 + alpha dz, s = s0 + alpha ds (m entries each).
struct ConeStep {
  const double *z0, *s0, *dz, *ds;
  double alpha;
};
// Takes the step into z, s (which may be step.z0, step.s0: each entry is read before it is written),
// and in the same pass computes hsde_residuals of (x, y, z, s, tau, kappa) and the NT scaling of the
// new (s, z) with the predictor's right-hand side qz from the new rz (compute_nt_scaling_and_affine_rhs's
// values, cones.h): the same values as the step and the two passes one after the other. scaling_ok is
// false if the new point is not strictly inside K (W and qz unspecified then). Returns whether every
// entry of the new z and s is finite; if not, r, W and qz are unspecified.
bool step_residuals_and_scaling(const ScaledProblem& P, const Eigen::VectorXd& x, const Eigen::VectorXd& y,
                                const ConeStep& step, VecOut z, VecOut s, double tau, double kappa, HsdeResiduals& r,
                                NtScaling& W, VecOut qz, bool& scaling_ok, const DenseGroups* groups = nullptr);

// Uses the cone-row sums of r (hsde_residuals of the same iterate: s and z enter through them).
IterateMetrics evaluate_iterate(const ScaledProblem& P, const DataNorms& norms, const HsdeResiduals& r,
                                const Eigen::VectorXd& x, const Eigen::VectorXd& y, double tau, double kappa);

// The metrics above of a point (x, y, z, s) in the user's units (tau = 1), from the user's problem:
// what the solver checks a result against when it solved an equivalent problem in other coordinates
// (rebalance.h). Certificate residuals are +inf (not computed).
IterateMetrics user_space_metrics(const Problem& P, const Eigen::VectorXd& x, const Eigen::VectorXd& y,
                                  const Eigen::VectorXd& z, const Eigen::VectorXd& s);

enum class Verdict { Continue, Optimal, PrimalInfeasible, DualInfeasible };

// Verdict under tolerances (feastol, abstol, reltol); the same rules serve the reduced-accuracy check.
Verdict check_termination(const IterateMetrics& m, double feastol, double abstol, double reltol);
bool meets_optimality(const IterateMetrics& m, double feastol, double abstol, double reltol);

}  // namespace scantwin::socp
