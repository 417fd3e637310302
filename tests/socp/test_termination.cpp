// The residual pass of the iteration (termination.h): hsde_residuals against a plain evaluation of its
// definitions, and step_and_hsde_residuals (the step of z and s taken in the residual pass of the new
// iterate) against the step followed by hsde_residuals, bit for bit.
#include <gtest/gtest.h>

#include <cstring>
#include <limits>
#include <random>

#include "designer/socp/cbf.h"
#include "designer/socp/equilibration.h"
#include "designer/socp/termination.h"

using namespace scantwin::socp;

namespace {
struct Point {
  Eigen::VectorXd x, y, z, s, dz, ds;
};
Point random_point(const ScaledProblem& P, std::mt19937_64& rng) {
  std::normal_distribution<double> N(0.0, 1.0);
  auto randn = [&](Eigen::Index k) {
    Eigen::VectorXd v(k);
    for (Eigen::Index i = 0; i < k; ++i) v[i] = N(rng);
    return v;
  };
  const Eigen::Index m = P.cones.num_rows;
  return Point{randn(P.c.size()), randn(P.b.size()), randn(m), randn(m), randn(m), randn(m)};
}
bool bits_equal(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), sizeof(double) * a.size()) == 0;
}
}  // namespace

TEST(SocpTermination, ResidualsMatchTheirDefinitions) {
  const ScaledProblem P = equilibrate(read_cbf(std::string(SCANTWIN_TEST_DATA) + "/socp/ccp_notch_N100.cbf"), 3);
  std::mt19937_64 rng(3);
  const Point q = random_point(P, rng);
  const double tau = 0.7, kappa = 0.2;
  const Eigen::Index m = P.cones.num_rows;
  Eigen::VectorXd rz_store(m);
  HsdeResiduals r(rz_store.data(), m);
  hsde_residuals(P, q.x, q.y, q.z, q.s, tau, kappa, r);
  const Eigen::MatrixXd G(P.Gr), A(P.A);
  const Eigen::VectorXd rx = A.transpose() * q.y + G.transpose() * q.z + tau * P.c;
  const Eigen::VectorXd rz = G * q.x + q.s - tau * P.h;
  EXPECT_LT((r.rx - rx).lpNorm<Eigen::Infinity>(), 1e-12 * (1.0 + rx.lpNorm<Eigen::Infinity>()));
  EXPECT_LT((r.rz - rz).lpNorm<Eigen::Infinity>(), 1e-12 * (1.0 + rz.lpNorm<Eigen::Infinity>()));
  EXPECT_NEAR(r.sz, q.s.dot(q.z), 1e-12 * (1.0 + q.s.norm() * q.z.norm()));
  EXPECT_NEAR(r.hz, P.h.dot(q.z), 1e-12 * (1.0 + P.h.norm() * q.z.norm()));
  EXPECT_NEAR(r.rt, kappa + P.c.dot(q.x) + P.b.dot(q.y) + P.h.dot(q.z), 1e-12 * (1.0 + std::abs(r.rt)));
}

TEST(SocpTermination, StepInTheResidualPassEqualsStepThenResiduals) {
  const ScaledProblem P = equilibrate(read_cbf(std::string(SCANTWIN_TEST_DATA) + "/socp/ccp_notch_N100.cbf"), 3);
  std::mt19937_64 rng(7);
  const Eigen::Index m = P.cones.num_rows;
  for (int trial = 0; trial < 3; ++trial) {
    const Point q = random_point(P, rng);
    const double alpha = 0.37 + 0.2 * trial, tau = 0.9, kappa = 0.1;
    // Reference: the step, then the residual pass.
    const Eigen::VectorXd z1 = q.z + alpha * q.dz, s1 = q.s + alpha * q.ds;
    Eigen::VectorXd rz_a(m), rz_b(m);
    HsdeResiduals ra(rz_a.data(), m), rb(rz_b.data(), m);
    hsde_residuals(P, q.x, q.y, z1, s1, tau, kappa, ra);
    // Fused, in place (z, s overwritten as in the solver).
    Eigen::VectorXd z = q.z, s = q.s;
    const ConeStep step{z.data(), s.data(), q.dz.data(), q.ds.data(), alpha};
    ASSERT_TRUE(step_and_hsde_residuals(P, q.x, q.y, step, z, s, tau, kappa, rb));
    EXPECT_TRUE(bits_equal(z, z1));
    EXPECT_TRUE(bits_equal(s, s1));
    EXPECT_TRUE(bits_equal(ra.rx, rb.rx));
    EXPECT_TRUE(bits_equal(ra.ry, rb.ry));
    EXPECT_TRUE(bits_equal(Eigen::VectorXd(ra.rz), Eigen::VectorXd(rb.rz)));
    for (auto f : {&HsdeResiduals::sz, &HsdeResiduals::hz, &HsdeResiduals::s2, &HsdeResiduals::z2,
                   &HsdeResiduals::rz2, &HsdeResiduals::gs2, &HsdeResiduals::rt})
      EXPECT_EQ(ra.*f, rb.*f);
  }
  // A step to a non-finite value is reported.
  Point q = random_point(P, rng);
  q.dz[5] = std::numeric_limits<double>::infinity();
  Eigen::VectorXd z = q.z, s = q.s, rz(m);
  HsdeResiduals r(rz.data(), m);
  EXPECT_FALSE(step_and_hsde_residuals(P, q.x, q.y, ConeStep{z.data(), s.data(), q.dz.data(), q.ds.data(), 0.5}, z, s,
                                       1.0, 1.0, r));
}
