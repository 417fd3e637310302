// Small problems with closed-form optima: LPs written as SOCPs, a ball constraint, an equality-constrained
// minimum-norm problem, degenerate problems, iteration limit, and argument validation.
#include <gtest/gtest.h>

#include <cmath>

#include "designer/socp/solver.h"
#include "socp_test_util.h"

using namespace scantwin::socp;
using socp_test::kkt_errors;
using socp_test::make_problem;

TEST(SocpClosedForm, BoxLpOptimumAtVertex) {
  // minimize c'x s.t. 0 <= x <= u: x_i = u_i if c_i < 0 else 0; optimum sum_i min(0, c_i u_i).
  const int n = 5;
  Eigen::VectorXd c(n), u(n);
  c << 1.0, -2.0, 0.5, -0.25, 3.0;
  u << 2.0, 1.5, 4.0, 8.0, 0.1;
  Eigen::MatrixXd G(2 * n, n);
  G << -Eigen::MatrixXd::Identity(n, n), Eigen::MatrixXd::Identity(n, n);
  Eigen::VectorXd h(2 * n);
  h << Eigen::VectorXd::Zero(n), u;
  const Problem P = make_problem(c, Eigen::MatrixXd(0, n), Eigen::VectorXd(0), G, h, 2 * n, {});
  const Result r = solve(P);
  ASSERT_EQ(r.status, Status::Solved) << r.full_report();
  double opt = 0.0;
  for (int i = 0; i < n; ++i) opt += std::min(0.0, c[i] * u[i]);
  EXPECT_NEAR(r.primal_objective, opt, 1e-7 * std::abs(opt));
  for (int i = 0; i < n; ++i) EXPECT_NEAR(r.x[i], c[i] < 0 ? u[i] : 0.0, 1e-6);
  EXPECT_LT(r.iterations, 30);
}

TEST(SocpClosedForm, LinearObjectiveOverBall) {
  // minimize c'x s.t. ||x - x0|| <= R: x = x0 - R c/||c||, optimum c'x0 - R ||c||. Cone row (R, x - x0) in Q.
  const int n = 4;
  Eigen::VectorXd c(n), x0(n);
  c << 1.0, -2.0, 2.0, 0.5;
  x0 << 0.3, -1.0, 2.0, 5.0;
  const double R = 2.5;
  Eigen::MatrixXd G = Eigen::MatrixXd::Zero(n + 1, n);
  G.bottomRows(n) = -Eigen::MatrixXd::Identity(n, n);
  Eigen::VectorXd h(n + 1);
  h << R, -x0;
  const Problem P = make_problem(c, Eigen::MatrixXd(0, n), Eigen::VectorXd(0), G, h, 0, {n + 1});
  const Result r = solve(P);
  ASSERT_EQ(r.status, Status::Solved) << r.full_report();
  const double opt = c.dot(x0) - R * c.norm();
  EXPECT_NEAR(r.primal_objective, opt, 1e-8 * std::abs(opt));
  const Eigen::VectorXd xs = x0 - R * c / c.norm();
  EXPECT_LE((r.x - xs).norm(), 1e-6);
}

TEST(SocpClosedForm, EqualityConstrainedMinimumNorm) {
  // minimize t s.t. (t, x) in Q, a'x = 1: x = a/||a||^2, t = 1/||a||. Dual: y = -1/||a|| (A'y + G'z + c = 0).
  const int k = 6, n = k + 1;  // variables (t, x)
  Eigen::VectorXd a(k);
  a << 1.0, 2.0, -1.0, 0.5, 3.0, -2.0;
  Eigen::VectorXd c = Eigen::VectorXd::Zero(n);
  c[0] = 1.0;
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(1, n);
  A.block(0, 1, 1, k) = a.transpose();
  Eigen::VectorXd b(1);
  b << 1.0;
  const Eigen::MatrixXd G = -Eigen::MatrixXd::Identity(n, n);
  const Problem P = make_problem(c, A, b, G, Eigen::VectorXd::Zero(n), 0, {n});
  const Result r = solve(P);
  ASSERT_EQ(r.status, Status::Solved) << r.full_report();
  EXPECT_NEAR(r.primal_objective, 1.0 / a.norm(), 1e-8);  // abstol = reltol = 1e-8
  EXPECT_LE((r.x.tail(k) - a / a.squaredNorm()).norm(), 1e-7);
  ASSERT_EQ(r.y.size(), 1);
  EXPECT_NEAR(r.y[0], -1.0 / a.norm(), 1e-7);
  const auto e = kkt_errors(P, r);
  EXPECT_LE(e.primal_eq, 1e-8);
  EXPECT_LE(e.dual, 1e-8);
}

TEST(SocpClosedForm, DegenerateLpWithNonUniqueSolutionAndRedundantRows) {
  // minimize x1 + x2 s.t. x1 + x2 >= 1 (three identical copies), x >= 0: optimum 1 on a whole face,
  // the dual multipliers of the copies are not unique either.
  Eigen::VectorXd c(2);
  c << 1.0, 1.0;
  Eigen::MatrixXd G(5, 2);
  G << -1, -1, -1, -1, -1, -1, -1, 0, 0, -1;
  Eigen::VectorXd h(5);
  h << -1, -1, -1, 0, 0;
  const Problem P = make_problem(c, Eigen::MatrixXd(0, 2), Eigen::VectorXd(0), G, h, 5, {});
  const Result r = solve(P);
  ASSERT_EQ(r.status, Status::Solved) << r.full_report();
  EXPECT_NEAR(r.primal_objective, 1.0, 1e-8);
  EXPECT_NEAR(r.x[0] + r.x[1], 1.0, 1e-8);
  EXPECT_GE(r.x.minCoeff(), -1e-9);
  EXPECT_NEAR(r.z.head(3).sum(), 1.0, 1e-7);  // total multiplier on the copies = 1
}

TEST(SocpClosedForm, DegenerateOptimumAtTheConeApex) {
  // minimize t s.t. (t, x1, x2) in Q, x1 = x2: optimum 0 at the apex (t, x) = 0, where s and z both
  // approach the boundary and the NT scaling degenerates.
  Eigen::VectorXd c(3);
  c << 1.0, 0.0, 0.0;
  Eigen::MatrixXd A(1, 3);
  A << 0.0, 1.0, -1.0;
  const Problem P = make_problem(c, A, Eigen::VectorXd::Zero(1), -Eigen::MatrixXd::Identity(3, 3),
                                 Eigen::VectorXd::Zero(3), 0, {3});
  const Result r = solve(P);
  ASSERT_EQ(r.status, Status::Solved) << r.full_report();
  EXPECT_NEAR(r.primal_objective, 0.0, 1e-7);
  EXPECT_LE(r.x.norm(), 1e-6);
}

TEST(SocpClosedForm, IterationLimitIsAStatusNotAnException) {
  Eigen::VectorXd c(2);
  c << 1.0, 1.0;
  Eigen::MatrixXd G(3, 2);
  G << -1, -1, -1, 0, 0, -1;
  Eigen::VectorXd h(3);
  h << -1, 0, 0;
  const Problem P = make_problem(c, Eigen::MatrixXd(0, 2), Eigen::VectorXd(0), G, h, 3, {});
  Settings st;
  st.max_iterations = 2;
  const Result r = solve(P, st);
  EXPECT_EQ(r.status, Status::MaxIterations) << r.full_report();
  EXPECT_EQ(r.iterations, 2);
  EXPECT_EQ(r.x.size(), 2);
}

TEST(SocpClosedForm, InvalidArgumentsThrow) {
  Settings st;
  st.feastol = -1.0;
  EXPECT_THROW(st.validate(), std::invalid_argument);
  st = Settings{};
  st.max_iterations = -3;
  EXPECT_THROW(st.validate(), std::invalid_argument);
  st = Settings{};
  st.feastol_inacc = 1e-12;  // tighter than feastol
  EXPECT_THROW(st.validate(), std::invalid_argument);
  EXPECT_NO_THROW(Settings{}.validate());

  Problem P = make_problem(Eigen::VectorXd::Ones(2), Eigen::MatrixXd(0, 2), Eigen::VectorXd(0),
                           -Eigen::MatrixXd::Identity(2, 2), Eigen::VectorXd::Zero(2), 2, {});
  P.soc_dims = {3};  // rows no longer add up
  EXPECT_THROW(solve(P), std::invalid_argument);
  P.soc_dims.clear();
  P.h[0] = NAN;
  EXPECT_THROW(solve(P), std::invalid_argument);
}

TEST(SocpClosedForm, StatusNamesAndReports) {
  EXPECT_STREQ(to_string(Status::Solved), "solved");
  EXPECT_STREQ(to_string(Status::PrimalInfeasible), "primal_infeasible");
  EXPECT_STREQ(to_string(Status::DualInfeasible), "dual_infeasible");
  EXPECT_STREQ(to_string(Status::MaxIterations), "max_iterations");
  EXPECT_STREQ(to_string(Status::NumericalError), "numerical_error");
  EXPECT_STREQ(to_string(Status::Inaccurate), "inaccurate");
  Result r;
  r.status = Status::Solved;
  r.iterations = 7;
  EXPECT_NE(r.brief_report().find("solved"), std::string::npos);
  EXPECT_NE(r.full_report().find("iterations       7"), std::string::npos);
}
