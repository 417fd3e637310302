// The CBF cases of tests/data/socp (copied from the shared socp-cases set) against their known optima.
// Reference values: README of the case set (CCP cases from an exact 1-D bisection, not from a solver).
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "designer/io/cbf.h"
#include "designer/socp/solver.h"

using namespace scantwin::socp;

namespace {
std::string data(const std::string& f) { return std::string(SCANTWIN_TEST_DATA) + "/socp/" + f; }

Result solve_file(const std::string& f, Settings st = {}) {
  const Problem P = read_cbf(data(f));
  return solve(P, st);
}
}  // namespace

// The README's claim (the reference to 1e-9 in under 25 iterations) asks for an accuracy that the default
// tolerances (1e-8: gap and residuals) do not imply, so it is checked at tolerances of 1e-10; at the
// defaults the objective must be within what they promise (1e-8 relative).
Settings tight_tolerances() {
  Settings st;
  st.feastol = st.abstol = st.reltol = 1e-10;
  return st;
}

TEST(SocpCbfCases, CcpNotchN3ReachesExactOptimum) {
  const Result d = solve_file("ccp_notch_N3.cbf");
  ASSERT_EQ(d.status, Status::Solved) << d.full_report();
  EXPECT_LE(std::abs(d.primal_objective - (-0.754477230)), 1e-8 * 0.754477230) << d.full_report();
  EXPECT_LT(d.iterations, 25);
  const Result r = solve_file("ccp_notch_N3.cbf", tight_tolerances());
  ASSERT_EQ(r.status, Status::Solved) << r.full_report();
  // README: a good interior-point solver reaches the reference to 1e-9 in under 25 iterations.
  EXPECT_LE(std::abs(r.primal_objective - (-0.754477230)), 1e-9 * 0.754477230) << r.full_report();
  EXPECT_NEAR(r.x[0], 0.7544772, 1e-7);
  EXPECT_NEAR(r.x[1], 0.3772386, 1e-7);
  EXPECT_NEAR(r.x[0], 2.0 * r.x[1], 1e-8);  // the active linear row 2 eta = rho
  EXPECT_LT(r.iterations, 25);
}

TEST(SocpCbfCases, CcpNotchN100ReachesExactOptimum) {
  const double ref = -0.377042423342088;
  const Result d = solve_file("ccp_notch_N100.cbf");
  ASSERT_EQ(d.status, Status::Solved) << d.full_report();
  EXPECT_LE(std::abs(d.primal_objective - ref), 1e-8 * std::abs(ref)) << d.full_report();
  EXPECT_LT(d.iterations, 25);
  const Result r = solve_file("ccp_notch_N100.cbf", tight_tolerances());
  ASSERT_EQ(r.status, Status::Solved) << r.full_report();
  EXPECT_LE(std::abs(r.primal_objective - ref), 1e-9 * std::abs(ref)) << r.full_report();
  EXPECT_NEAR(r.x[0], 0.377042423, 1e-9);
  EXPECT_NEAR(r.x[1], 0.188521212, 1e-9);
  EXPECT_NEAR(r.x[0], 2.0 * r.x[1], 1e-9);
  EXPECT_LT(r.iterations, 25);
}

TEST(SocpCbfCases, CvxoptUserGuideExample) {
  const Result r = solve_file("cvxopt_socp_example.cbf");
  ASSERT_EQ(r.status, Status::Solved) << r.full_report();
  EXPECT_NEAR(r.primal_objective, -38.346368, 1e-5);
  EXPECT_NEAR(r.x[0], -5.0143, 1e-3);
  EXPECT_NEAR(r.x[1], -5.7668, 1e-3);
  EXPECT_NEAR(r.x[2], -8.5216, 1e-3);
}

TEST(SocpCbfCases, EcosSmallProblemsHaveZeroOptimum) {
  for (const char* f : {"ecos_norm.cbf", "ecos_quad_over_lin.cbf", "ecos_sq_norm.cbf", "ecos_sum_sq.cbf"}) {
    const Result r = solve_file(f);
    ASSERT_EQ(r.status, Status::Solved) << f << "\n" << r.full_report();
    EXPECT_NEAR(r.primal_objective, 0.0, 1e-7) << f;
    EXPECT_LT(r.iterations, 30) << f;
  }
}

TEST(SocpCbfCases, EcosInvPosUnattainedInfimumIsNotClaimedSolved) {
  const Result r = solve_file("ecos_inv_pos.cbf");
  EXPECT_TRUE(r.status == Status::Inaccurate || r.status == Status::MaxIterations) << r.full_report();
}
