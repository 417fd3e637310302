// Infeasible and unbounded problems: status and the certificate, checked directly on the problem data.
//   primal infeasible: A'y + G'z = 0, h'z + b'y < 0, z in K*  (K self-dual)
//   dual infeasible:   A x = 0, G x + s = 0, s in K, c'x < 0
#include <gtest/gtest.h>

#include <algorithm>

#include "designer/socp/solver.h"
#include "socp_test_util.h"

using namespace scantwin::socp;
using socp_test::cone_margin;
using socp_test::make_problem;

namespace {
void expect_primal_certificate(const Problem& P, const Result& r) {
  const Eigen::MatrixXd A(P.A), G(P.G);
  Eigen::VectorXd d = G.transpose() * r.z;
  if (P.b.size()) d += A.transpose() * r.y;
  const double hzby = P.h.dot(r.z) + (P.b.size() ? P.b.dot(r.y) : 0.0);
  EXPECT_LT(hzby, 0.0);
  EXPECT_LE(d.norm(), 1e-7 * std::abs(hzby));
  EXPECT_GE(cone_margin(P, r.z), -1e-9 * r.z.norm());
  // The reported residual is that of the returned vectors (here: no cone violation beyond rounding).
  const double res = std::max(d.lpNorm<Eigen::Infinity>(), std::max(0.0, -cone_margin(P, r.z))) / -hzby;
  EXPECT_NEAR(r.certificate_residual, res, 1e-12 + 1e-9 * res);
  EXPECT_LE(r.certificate_residual, 1e-7);
}
void expect_dual_certificate(const Problem& P, const Result& r) {
  const Eigen::MatrixXd A(P.A), G(P.G);
  const double cx = P.c.dot(r.x);
  EXPECT_LT(cx, 0.0);
  if (P.b.size()) {
    EXPECT_LE((A * r.x).norm(), 1e-7 * std::abs(cx));
  }
  EXPECT_LE((G * r.x + r.s).norm(), 1e-7 * std::abs(cx));
  EXPECT_GE(cone_margin(P, r.s), -1e-9 * r.s.norm());
  double res = (G * r.x + r.s).lpNorm<Eigen::Infinity>();
  if (P.b.size()) res = std::max(res, (A * r.x).lpNorm<Eigen::Infinity>());
  res = std::max(res, -cone_margin(P, r.s)) / -cx;
  EXPECT_NEAR(r.certificate_residual, res, 1e-12 + 1e-9 * res);
  EXPECT_LE(r.certificate_residual, 1e-7);
}
}  // namespace

TEST(SocpInfeasibility, LpPrimalInfeasible) {
  // x >= 1 and x <= 0.
  Eigen::MatrixXd G(2, 1);
  G << -1, 1;
  Eigen::VectorXd h(2);
  h << -1, 0;
  const Problem P = make_problem(Eigen::VectorXd::Ones(1), Eigen::MatrixXd(0, 1), Eigen::VectorXd(0), G, h, 2, {});
  const Result r = solve(P);
  ASSERT_EQ(r.status, Status::PrimalInfeasible) << r.full_report();
  expect_primal_certificate(P, r);
}

TEST(SocpInfeasibility, SocPrimalInfeasibleWithEquality) {
  // ||(x1, x2)|| <= 1 (cone (1, x1, x2)) and x1 + x2 = 3 (distance of the line to 0 is 3/sqrt(2) > 1).
  Eigen::MatrixXd G = Eigen::MatrixXd::Zero(3, 2);
  G(1, 0) = -1;
  G(2, 1) = -1;
  Eigen::VectorXd h(3);
  h << 1, 0, 0;
  Eigen::MatrixXd A(1, 2);
  A << 1, 1;
  Eigen::VectorXd b(1);
  b << 3;
  Eigen::VectorXd c(2);
  c << 1, -1;
  const Problem P = make_problem(c, A, b, G, h, 0, {3});
  const Result r = solve(P);
  ASSERT_EQ(r.status, Status::PrimalInfeasible) << r.full_report();
  expect_primal_certificate(P, r);
}

TEST(SocpInfeasibility, SocDualInfeasibleUnbounded) {
  // minimize -x1 s.t. (x0, x1, x2) in Q and x0 - x1 <= 1 ... the ray (1, 1, 0) keeps x0 - x1 = 0 and
  // drives -x1 -> -inf: unbounded.
  Eigen::VectorXd c(3);
  c << 0, -1, 0;
  Eigen::MatrixXd G(4, 3);
  G << 1, -1, 0,  //
      -1, 0, 0,   //
      0, -1, 0,   //
      0, 0, -1;
  Eigen::VectorXd h(4);
  h << 1, 0, 0, 0;
  const Problem P = make_problem(c, Eigen::MatrixXd(0, 3), Eigen::VectorXd(0), G, h, 1, {3});
  const Result r = solve(P);
  ASSERT_EQ(r.status, Status::DualInfeasible) << r.full_report();
  expect_dual_certificate(P, r);
}

TEST(SocpInfeasibility, LpDualInfeasibleWithEquality) {
  // minimize -x1 - x2 s.t. x1 - x2 = 0, x >= 0: ray (1, 1).
  Eigen::VectorXd c(2);
  c << -1, -1;
  Eigen::MatrixXd A(1, 2);
  A << 1, -1;
  const Problem P = make_problem(c, A, Eigen::VectorXd::Zero(1), -Eigen::MatrixXd::Identity(2, 2),
                                 Eigen::VectorXd::Zero(2), 2, {});
  const Result r = solve(P);
  ASSERT_EQ(r.status, Status::DualInfeasible) << r.full_report();
  expect_dual_certificate(P, r);
}
