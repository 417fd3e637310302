// Re-centering a cone by a Lorentz boost (designer/socp/rebalance.h): the boost is an automorphism of
// Q with the inverse-transpose pairing the solver relies on, the half-angle boost is the NT scaling's
// own axis (checked through the NT identity s = eta^2 Wbar^2 z, Wbar the boost by theta_w), and a
// boosted problem is the same problem: its solution mapped back solves the original.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "designer/socp/rebalance.h"
#include "designer/socp/solver.h"
#include "socp_test_util.h"

using namespace scantwin::socp;

namespace {
double det(const Eigen::VectorXd& u) { return u[0] * u[0] - u.tail(u.size() - 1).squaredNorm(); }

// A point strictly inside Q^q: a random tail, a head above its norm by a factor (1 + margin).
Eigen::VectorXd interior(std::mt19937_64& rng, int q, double margin) {
  std::normal_distribution<double> N(0.0, 1.0);
  Eigen::VectorXd u(q);
  for (int i = 1; i < q; ++i) u[i] = N(rng);
  u[0] = (1.0 + margin) * u.tail(q - 1).norm();
  return u;
}

Eigen::VectorXd unit(std::mt19937_64& rng, int n) {
  std::normal_distribution<double> N(0.0, 1.0);
  Eigen::VectorXd v(n);
  for (int i = 0; i < n; ++i) v[i] = N(rng);
  return v.normalized();
}
}  // namespace

TEST(SocpRebalance, BoostIsAnAutomorphismOfTheConeAndItsInverseTransposePairsWithIt) {
  std::mt19937_64 rng(2301);
  for (int q : {2, 3, 5, 12}) {
    for (double t : {-3.0, -0.4, 0.7, 6.0}) {
      const Eigen::VectorXd axis = unit(rng, q - 1);
      const Eigen::VectorXd s = interior(rng, q, 0.3), z = interior(rng, q, 0.05);
      Eigen::VectorXd bs = s, bz = z;
      apply_boost(axis, -t, bs.data(), q);  // s' = B s
      apply_boost(axis, +t, bz.data(), q);  // z' = B^{-T} z
      EXPECT_NEAR(det(bs), det(s), 1e-10 * std::cosh(2 * t) * s.squaredNorm()) << q << " " << t;
      EXPECT_GT(bs[0], 0.0);
      EXPECT_NEAR(bs.dot(bz), s.dot(z), 1e-12 * std::cosh(2 * t) * s.norm() * z.norm()) << q << " " << t;
      // boost(t) is the inverse of boost(-t).
      Eigen::VectorXd back = bs;
      apply_boost(axis, t, back.data(), q);
      EXPECT_LE((back - s).norm(), 1e-12 * std::cosh(t) * std::cosh(t) * s.norm()) << q << " " << t;
    }
  }
}

// The NT scaling of (s, z) is W = eta Wbar with Wbar the boost by theta_w along the axis, W^2 z = s,
// eta^2 = sqrt(det s / det z). half_angle_boost returns theta = theta_w / 2, so s = eta^2 boost(4 theta) z;
// after the boost the pair's angle is halved (the next half-angle boost is theta / 2, same axis), and
// both relative margins grow.
TEST(SocpRebalance, HalfAngleBoostHalvesTheNtScalingsAngle) {
  std::mt19937_64 rng(2302);
  for (int q : {2, 3, 7}) {
    for (double spread : {0.5, 2.0, 4.0}) {
      // s = eta^2 Wbar^2 z for a chosen Wbar: the NT scaling is known in closed form. (s's relative margin
      // is that of z over e^{4 spread}: 4e-9 at spread 4, which bounds how well theta is determined.)
      const Eigen::VectorXd axis = unit(rng, q - 1), z = interior(rng, q, 0.1);
      Eigen::VectorXd s = z;
      apply_boost(axis, 2.0 * spread, s.data(), q);
      s *= 4.0;  // eta^2 = 4
      ConeBoost b;
      ASSERT_TRUE(half_angle_boost(s.data(), z.data(), q, b));
      EXPECT_NEAR(b.theta, spread / 2.0, 1e-7 * spread) << q << " " << spread;
      EXPECT_NEAR(b.axis.dot(axis), 1.0, 1e-7);
      Eigen::VectorXd bs = s, bz = z;
      apply_boost(b.axis, -b.theta, bs.data(), q);
      apply_boost(b.axis, +b.theta, bz.data(), q);
      ConeBoost b2;
      ASSERT_TRUE(half_angle_boost(bs.data(), bz.data(), q, b2));
      EXPECT_NEAR(b2.theta, spread / 4.0, 1e-7 * spread) << q << " " << spread;
      EXPECT_GT(relative_margin(bs.data(), bz.data(), q), relative_margin(s.data(), z.data(), q));
    }
  }
}

// A random feasible, bounded SOCP (orthant rows and cones of dimension 3 and 4 on a dense G), one cone
// boosted by boosted_problem: solved, its solution mapped back by unboost_cone_vectors meets the ORIGINAL
// problem's KKT conditions, and both objectives agree.
TEST(SocpRebalance, BoostedProblemIsTheSameProblem) {
  std::mt19937_64 rng(2303);
  std::normal_distribution<double> N(0.0, 1.0);
  const int n = 6, l = 4;
  const std::vector<int> socs = {3, 4, 3};
  const int m = l + 10;
  Eigen::MatrixXd G(m, n);
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < n; ++j) G(i, j) = N(rng);
  // h = G x0 + s0 with s0 inside K (feasible), c = -G' z0 with z0 inside K (bounded).
  Eigen::VectorXd s0(m), z0(m);
  for (int i = 0; i < l; ++i) {
    s0[i] = 1.0;
    z0[i] = 1.0;
  }
  int o = l;
  for (int q : socs) {
    s0.segment(o, q) = interior(rng, q, 0.5);
    z0.segment(o, q) = interior(rng, q, 0.5);
    o += q;
  }
  Eigen::VectorXd x0(n);
  for (int j = 0; j < n; ++j) x0[j] = N(rng);
  const Problem P = socp_test::make_problem(-G.transpose() * z0, Eigen::MatrixXd(0, n), Eigen::VectorXd(0), G,
                                            G * x0 + s0, l, socs);
  ConeBoost b;
  b.cone = 1;
  b.offset = l + 3;
  b.dim = 4;
  b.axis = unit(rng, 3);
  b.theta = 2.5;  // B's condition number e^5 ~ 150
  const Problem Pb = boosted_problem(P, {b});
  const Result ro = solve(P);
  Result rb = solve(Pb);
  ASSERT_EQ(ro.status, Status::Solved) << ro.full_report();
  ASSERT_EQ(rb.status, Status::Solved) << rb.full_report();
  unboost_cone_vectors({b}, rb.s, rb.z);
  const socp_test::KktErrors e = socp_test::kkt_errors(P, rb);
  EXPECT_LE(e.primal_cone, 1e-7);
  EXPECT_LE(e.dual, 1e-7);
  EXPECT_LE(e.gap, 1e-6);
  EXPECT_GE(e.s_margin, -1e-9);
  EXPECT_GE(e.z_margin, -1e-9);
  EXPECT_NEAR(rb.primal_objective, ro.primal_objective, 1e-7 * std::max(1.0, std::abs(ro.primal_objective)));
}
