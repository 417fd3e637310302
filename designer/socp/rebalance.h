// Re-centering a second-order cone by a hyperbolic rotation (a Lorentz boost, an automorphism of Q)
// when the iterate's own coordinates can no longer hold how close it is to the cone's boundary.
//
// Why: near the optimum an active cone has s ~ sigma1 c1 + sigma2 c2 and z ~ zeta1 c1 + zeta2 c2 in
// the Jordan frame c1,2 = (1, +-n)/2, with sigma2, zeta1 -> 0. Stored as (s0, s1), the margin s0 - ||s1||
// = sigma2 is known only to eps * s0, so once sigma2 / sigma1 (the cone's relative margin) nears 1e-16 the
// iterate, its NT scaling W (eigenvalues eta^2 e^{+-2 theta_w}) and every KKT solve built on them are
// rounding noise along the direction that decides the step. How soon that happens depends on
// sigma1 zeta2 against the cone's complementarity: CBLIB's sched_*_orig hold a rotated cone written as
// Q^3 with x0 + x1 = 1 and x0 ~ -x1 ~ 2.5e4, whose relative margin is 1e-15 at relative gap 1e-7
// (bench/socp/RESULTS_cblib.md), while a well-scaled cone is at 1e-10 there.
// A boost B along n by -theta maps Q onto Q (det B = 1, B^{-T} = J B J is the boost by +theta), and
// s' = B s, z' = B^{-T} z multiply both relative margins by e^{2 theta}, leave s'z' = s'z, the objective,
// the dual residual (G'^T z' = G^T z for G' = B G) and the barrier unchanged: the same problem in other
// coordinates of that cone. theta = theta_w / 2 (half the NT scaling's hyperbolic angle, the W of
// (s', z') then has angle theta_w / 2) brings the relative margins from 1e-12 to ~1e-6 and gives B a
// condition number e^{2 theta} ~ 2 a (a = cosh theta_w) that the data then carries.
// The solver (solver.cpp) applies it by a warm restart: the iteration stops once a cone's relative
// margin is below kRebalanceMargin, the problem's cone rows get G' = B G, h' = B h, the iterate is
// mapped (s' = B s, z' = B^{-T} z) and the iteration continues on the new problem; the result is mapped
// back (s = B^{-1} s', z = B^T z') and its status checked against the ORIGINAL problem's residuals.
#pragma once

#include <Eigen/Dense>
#include <vector>

#include "designer/socp/problem.h"
#include "designer/socp/result.h"

namespace scantwin::socp {

// A cone's relative margin min(sigma2 / sigma1, zeta1 / zeta2) below which it is re-centered: about 4,500
// ulps of the head, so that the mapped iterate still carries its margin to ~2e-4 relative. The cones of
// the other CBLIB families end their solves above it (least over a solve's non-final iterates, measured:
// qssp30 2.5e-11, sambal 9.4e-12, chainsing_1000_2 1.1e-10, nql30 2.2e-10); sched_50_50_orig passes it
// at iteration 27 (6e-13) and reaches 1e-15 by iteration 30.
constexpr double kRebalanceMargin = 1e-12;
// Only cones up to this dimension (B G mixes the cone's rows: a dense q x (columns) block; the large
// cones, expanded in the KKT system, would lose their sparsity).
constexpr int kRebalanceMaxDim = 32;
// Re-centerings per solve (each one a warm restart with a new equilibration and factorization analysis).
// Each cone is re-centered at most once: after a half-angle boost a cone converging to its optimum has
// relative margins ~1e-6 left (sched_*_orig: one boost each); one that needs another is running off
// along its boundary towards an unattained infimum (ECOS's inv_pos: x ~ 1e8 after two boosts, where
// the returned point's gap s'z is rounding noise of 1e-8 in the user's coordinates), where chasing it
// would only turn an honest "inaccurate" into a claim the user's coordinates cannot back.
constexpr int kMaxRebalances = 3;

// A boost of cone `cone` (rows offset .. offset + dim - 1 of G, h, s, z): B = boost by -theta along the
// unit vector axis (dim - 1 entries) acts on s, B^{-T} = boost by +theta on z.
struct ConeBoost {
  int cone = 0, offset = 0, dim = 0;
  Eigen::VectorXd axis;
  double theta = 0.0;
};

// v <- boost(t) v on one cone block of q entries: (v0, v1) -> (ch v0 + sh n'v1, v1 + n (sh v0 + (ch - 1) n'v1)),
// ch = cosh t, sh = sinh t (a symmetric matrix; boost(-t) is its inverse).
void apply_boost(const Eigen::VectorXd& axis, double t, double* v, int q);

// The cone's relative margin min(sigma2 / sigma1, zeta1 / zeta2) of s, z strictly inside Q^q.
double relative_margin(const double* s, const double* z, int q);

// The boost that halves the NT scaling's hyperbolic angle of (s, z) (strictly inside Q^q, q >= 2):
// axis = q_w / ||q_w||, theta = asinh(||q_w||) / 2 for the NT point wbar = (a, q_w). False if the NT
// point is the identity (nothing to re-center) or not finite.
bool half_angle_boost(const double* s, const double* z, int q, ConeBoost& b);

// The problem with each boosted cone's rows of G and h replaced by B G and B h (B = boost by -theta).
Problem boosted_problem(const Problem& P, const std::vector<ConeBoost>& boosts);

// The iterate of the boosted problem in the original problem's coordinates: s <- B^{-1} s, z <- B^T z
// (in place, m entries each).
void unboost_cone_vectors(const std::vector<ConeBoost>& boosts, Eigen::VectorXd& s, Eigen::VectorXd& z);

}  // namespace scantwin::socp
