// Concave-convex procedure for fixed alpha (paper section 3.5, eqs. 23-28).
//
// Multiplying eqs. 19-21 by |F_d| (eqs. 23-25) gives, with v(rho, eta) affine in (rho, eta),
//   eq. 23  |W_S| |F_d(eta)|       <= |v19|,  v19 = L0 F_n(rho) + F_d(eta)
//   eq. 24  r_m |F_d(eta)|         <= |v20|,  v20 = L0 F_n(rho) + sigma F_d(eta)
//   eq. 25  lambda |L0| |F_n(rho)| <= |v19|   (r_g |F_d| = lambda |L0 F_n|, eq. 17)
// The right sides are convex in (rho, eta), so each constraint is a difference of convex functions. The
// CCP replaces |v| by its linearization at the previous iterate u0 = v(rho_{i-1}, eta_{i-1}),
// Re(conj(u0)/|u0| v) <= |v| (eqs. 26-28), an inner approximation: every solution of the linearized
// problem satisfies eqs. 19-21. Each constraint is then one second-order cone of dimension 3:
//   (1 + margin) || (c a_k, c b_k x) || <= Re(conj(u0)/|u0| v(rho, eta)),
// with F_n = a_k + j b_k rho, F_d = a_k + j b_k eta, a_k = omega^2 - w_k^2, b_k = 2 omega w_k.
// Each cone's rows are scaled by one positive factor (1 / largest absolute entry) so the data is O(1).
// Linear rows: -eta <= 0, beta eta - rho <= 0, rho <= 1 (eq. 22). Objective: maximize rho (paper 4.2:
// "searches the feasible set of the parameter with larger rho").
//
// Constraint generation (Options::ccp_constraint_generation, on by default): of the ~3 N cones only a
// handful bind, so each subproblem is first solved on a working set (the cones with the least slack
// at the linearization point), then every omitted cone is evaluated at the solution; the violated or
// nearly touching ones (slack < 1e-7 on the unit-scaled data) join the set and it is solved again.
// The reduced problem is a relaxation of the full one, so a solution satisfying every cone is
// optimal for the full subproblem, and infeasibility of the reduced one proves the full one
// infeasible. Any other solver outcome on a reduced problem falls back to the full subproblem.
//
// The face rho = 1 (small alpha, or a design whose best filter is the widest one): when the optimum
// has rho on its bound 1, eta is not fixed by the objective; every eta of an interval [eta_lo, eta_hi]
// is optimal (eta_lo often 0 from eq. 22, eta_hi where a larger eta, i.e. a lower peak gain rho/eta,
// would break eq. 26 or 27). An interior-point solver returns some interior point of that interval
// that depends on its path and on the cones present (full vs reduced problem: 0.0036 vs 0.0087 on the
// default scenario, interval (0, 0.0123]). The CCP therefore fixes the choice itself: eta = the
// midpoint of the interval, computed over all cones of the subproblem (rho_one_face), i.e. equal room
// towards the larger peak gain and towards the constraint that bounds eta. The result is the same
// with and without constraint generation.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "designer/core/constraints.h"
#include "designer/core/options.h"
#include "designer/socp/problem.h"
#include "designer/socp/result.h"

namespace scantwin::designer {

// Which constraint each cone of a subproblem encodes (for tests and reports).
struct ConeTag {
  int family = 0;  // 19, 20 or 21
  std::size_t k = 0;
};

struct Subproblem {
  socp::Problem problem;     // variables x = (rho, eta)
  std::vector<ConeTag> cones;
};

// Eqs. 26-28 (+22) linearized at (rho_prev, eta_prev), as an SOCP in our solver's standard form.
Subproblem build_ccp_subproblem(const DesignGrid& g, double alpha, double rho_prev, double eta_prev,
                                const Options& options);

// The face rho = 1 of a CCP subproblem: the interval (eta_lo, eta_hi) of eta with (1, eta) feasible for
// every row and cone, found in closed form (each cone gives a quadratic in eta) from a point eta_start
// strictly inside it. Returns false (and leaves eta_lo, eta_hi alone) when eta_start is not strictly
// feasible at rho = 1 or the interval is unbounded. Throws std::invalid_argument for a problem that is
// not CCP-shaped (2 variables, 3-dim cones, no equality rows).
bool rho_one_face(const socp::Problem& p, double eta_start, double& eta_lo, double& eta_hi);

struct CcpIterate {
  double rho = 0.0, eta = 0.0;
  socp::Status status = socp::Status::NumericalError;
  int solver_iterations = 0;
  double solve_time_s = 0.0;
  bool verified = false;  // eqs. 19-22 hold when evaluated directly (check_constraints)
};

enum class CcpOutcome {
  Feasible,        // at least one verified iterate: alpha is achievable
  Infeasible,      // the first subproblem is primal infeasible: no filter found for this alpha
  SolverFailure    // the solver returned another status (or an unverifiable point) before any verified iterate
};
const char* to_string(CcpOutcome outcome);

struct CcpResult {
  CcpOutcome outcome = CcpOutcome::SolverFailure;
  double rho = 0.0, eta = 0.0;   // last verified iterate (Feasible)
  bool converged = false;         // rho/eta stopped moving within ccp_tol
  std::vector<CcpIterate> iterates;
  bool solver_trouble = false;    // a status other than Solved (or an unverifiable point) ended the CCP
  std::string note;               // solver trouble or iteration cap, if any (one line)
  double solve_time_s = 0.0;      // sum of solver wall times
};

// Called with each subproblem before it is solved (e.g. to export it as CBF); iteration is 1-based.
using SubproblemHook = std::function<void(const Subproblem&, int iteration)>;

// CCP at fixed alpha from (rho0, eta0).
CcpResult run_ccp(const DesignGrid& g, double alpha, double rho0, double eta0, const Options& options,
                  const SubproblemHook& hook = {});

}  // namespace scantwin::designer
