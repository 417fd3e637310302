// The residual pass of the iteration (termination.h): hsde_residuals against a plain evaluation of its
// definitions, and step_residuals_and_scaling (the step of z and s, the new iterate's residuals and its
// NT scaling in one pass) against the step followed by hsde_residuals and the scaling pass, bit for bit;
// both row by row and with the CHOLMOD backend's 4-cone groups (DenseGroups), and the two against each
// other.
#include <gtest/gtest.h>

#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include "designer/io/cbf.h"
#include "designer/socp/equilibration.h"
#include "designer/socp/kkt.h"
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
// The CCP-shaped test problem and its backend's 4-cone groups (most of its 300 cones).
struct GroupedProblem {
  ScaledProblem P;
  std::unique_ptr<KktBackend> backend;
  const DenseGroups* groups;
  int grouped_cones = 0;
  GroupedProblem()
      : P(equilibrate(read_cbf(std::string(SCANTWIN_TEST_DATA) + "/socp/ccp_notch_N100.cbf"), 3)),
        backend(make_cholmod_backend(P, 1e-13)),
        groups(backend->dense_groups()) {
    if (groups)
      for (const auto& run : groups->runs) grouped_cones += 4 * run.ngroups;
  }
};
}  // namespace

TEST(SocpTermination, ResidualsMatchTheirDefinitions) {
  const GroupedProblem gp;
  const ScaledProblem& P = gp.P;
  ASSERT_NE(gp.groups, nullptr);
  ASSERT_GE(gp.grouped_cones, 200);  // the grouped path is what is tested here
  for (const DenseGroups* groups : {static_cast<const DenseGroups*>(nullptr), gp.groups}) {
  std::mt19937_64 rng(3);
  const Point q = random_point(P, rng);
  const double tau = 0.7, kappa = 0.2;
  const Eigen::Index m = P.cones.num_rows;
  Eigen::VectorXd rz_store(m);
  HsdeResiduals r(rz_store.data(), m);
  hsde_residuals(P, q.x, q.y, q.z, q.s, tau, kappa, r, groups);
  const Eigen::MatrixXd G(P.Gr), A(P.A);
  const Eigen::VectorXd rx = A.transpose() * q.y + G.transpose() * q.z + tau * P.c;
  const Eigen::VectorXd rz = G * q.x + q.s - tau * P.h;
  EXPECT_LT((r.rx - rx).lpNorm<Eigen::Infinity>(), 1e-12 * (1.0 + rx.lpNorm<Eigen::Infinity>()));
  EXPECT_LT((r.rz - rz).lpNorm<Eigen::Infinity>(), 1e-12 * (1.0 + rz.lpNorm<Eigen::Infinity>()));
  EXPECT_NEAR(r.sz, q.s.dot(q.z), 1e-12 * (1.0 + q.s.norm() * q.z.norm()));
  EXPECT_NEAR(r.hz, P.h.dot(q.z), 1e-12 * (1.0 + P.h.norm() * q.z.norm()));
  EXPECT_NEAR(r.rt, kappa + P.c.dot(q.x) + P.b.dot(q.y) + P.h.dot(q.z), 1e-12 * (1.0 + std::abs(r.rt)));
  // The scaled norms, against their definitions with E_G per block expanded to the rows.
  Eigen::VectorXd eg(m);
  const int l = P.cones.num_nonneg;
  for (int i = 0; i < l; ++i) eg[i] = P.EGb[i];
  for (int j = 0; j < P.cones.num_soc(); ++j)
    eg.segment(P.cones.soc_offsets[j], P.cones.soc_dims[j]).setConstant(P.EGb[l + j]);
  const double s2 = q.s.cwiseQuotient(eg).squaredNorm(), z2 = q.z.cwiseProduct(eg).squaredNorm();
  const double rz2 = rz.cwiseQuotient(eg).squaredNorm(), gs2 = (rz + tau * P.h).cwiseQuotient(eg).squaredNorm();
  EXPECT_NEAR(r.s2, s2, 1e-12 * s2);
  EXPECT_NEAR(r.z2, z2, 1e-12 * z2);
  EXPECT_NEAR(r.rz2, rz2, 1e-12 * rz2);
  EXPECT_NEAR(r.gs2, gs2, 1e-12 * gs2);
  }
}

// The grouped rows (4 cones per vector step) give the row-by-row values of every entry written (z, s
// bit for bit; rz equal as numbers: only the sign of an exact zero may differ) and the sums over rows
// up to their order of summation.
TEST(SocpTermination, GroupedRowsGiveTheRowByRowValues) {
  const GroupedProblem gp;
  const ScaledProblem& P = gp.P;
  ASSERT_NE(gp.groups, nullptr);
  ASSERT_GE(gp.grouped_cones, 200);
  const Eigen::Index m = P.cones.num_rows;
  std::mt19937_64 rng(17);
  for (int trial = 0; trial < 3; ++trial) {
    const Point q = random_point(P, rng);
    const double alpha = 0.3 + 0.25 * trial, tau = 0.8, kappa = 0.3;
    Eigen::VectorXd za = q.z, sa = q.s, zb = q.z, sb = q.s, rz_a(m), rz_b(m), qza(m), qzb(m);
    HsdeResiduals ra(rz_a.data(), m), rb(rz_b.data(), m);
    NtScaling Wa, Wb;
    bool oka = true, okb = true;
    ASSERT_TRUE(step_residuals_and_scaling(P, q.x, q.y, ConeStep{za.data(), sa.data(), q.dz.data(), q.ds.data(), alpha},
                                           za, sa, tau, kappa, ra, Wa, qza, oka));
    ASSERT_TRUE(step_residuals_and_scaling(P, q.x, q.y, ConeStep{zb.data(), sb.data(), q.dz.data(), q.ds.data(), alpha},
                                           zb, sb, tau, kappa, rb, Wb, qzb, okb, gp.groups));
    EXPECT_TRUE(bits_equal(za, zb));
    EXPECT_TRUE(bits_equal(sa, sb));
    for (Eigen::Index i = 0; i < m; ++i) ASSERT_EQ(rz_a[i], rz_b[i]) << "row " << i;
    EXPECT_LE((ra.rx - rb.rx).lpNorm<Eigen::Infinity>(), 1e-13 * (1.0 + ra.rx.lpNorm<Eigen::Infinity>()));
    EXPECT_TRUE(bits_equal(ra.ry, rb.ry));
    for (auto f : {&HsdeResiduals::sz, &HsdeResiduals::hz, &HsdeResiduals::s2, &HsdeResiduals::z2,
                   &HsdeResiduals::rz2, &HsdeResiduals::gs2, &HsdeResiduals::rt})
      EXPECT_NEAR(ra.*f, rb.*f, 1e-13 * (1.0 + std::abs(ra.*f)));
  }
  // A non-finite step in a grouped row (the first run's first cone) is reported.
  const int row = P.cones.soc_offsets[gp.groups->runs.front().soc0] + 1;
  Point q = random_point(P, rng);
  q.ds[row] = std::numeric_limits<double>::quiet_NaN();
  Eigen::VectorXd z = q.z, s = q.s, rz(m), qz(m);
  HsdeResiduals r(rz.data(), m);
  NtScaling W;
  bool scaling_ok = true;
  EXPECT_FALSE(step_residuals_and_scaling(P, q.x, q.y, ConeStep{z.data(), s.data(), q.dz.data(), q.ds.data(), 0.5}, z,
                                          s, 1.0, 1.0, r, W, qz, scaling_ok, gp.groups));
}

TEST(SocpTermination, StepInTheResidualPassEqualsStepThenResiduals) {
  const GroupedProblem gp;
  const ScaledProblem& P = gp.P;
  std::mt19937_64 rng(7);
  const Eigen::Index m = P.cones.num_rows;
  for (int trial = 0; trial < 6; ++trial) {
    const DenseGroups* groups = trial % 2 ? gp.groups : nullptr;
    const Point q = random_point(P, rng);
    const double alpha = 0.37 + 0.2 * trial, tau = 0.9, kappa = 0.1;
    // Reference: the step, then the residual pass.
    const Eigen::VectorXd z1 = q.z + alpha * q.dz, s1 = q.s + alpha * q.ds;
    Eigen::VectorXd rz_a(m), rz_b(m);
    HsdeResiduals ra(rz_a.data(), m), rb(rz_b.data(), m);
    hsde_residuals(P, q.x, q.y, z1, s1, tau, kappa, ra, groups);
    // Fused, in place (z, s overwritten as in the solver). The random point is not inside K: no
    // scaling, but every residual is still taken.
    Eigen::VectorXd z = q.z, s = q.s, qz(m);
    const ConeStep step{z.data(), s.data(), q.dz.data(), q.ds.data(), alpha};
    NtScaling W;
    bool scaling_ok = true;
    ASSERT_TRUE(step_residuals_and_scaling(P, q.x, q.y, step, z, s, tau, kappa, rb, W, qz, scaling_ok, groups));
    EXPECT_FALSE(scaling_ok);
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
  Eigen::VectorXd z = q.z, s = q.s, rz(m), qz(m);
  HsdeResiduals r(rz.data(), m);
  NtScaling W;
  bool scaling_ok = true;
  EXPECT_FALSE(step_residuals_and_scaling(P, q.x, q.y, ConeStep{z.data(), s.data(), q.dz.data(), q.ds.data(), 0.5}, z,
                                          s, 1.0, 1.0, r, W, qz, scaling_ok));
}

// The step's pass also takes the NT scaling and the predictor's right-hand side of the new point, in
// chunks of cones (step_residuals_and_scaling): the same bits as the step, hsde_residuals and
// compute_nt_scaling_and_affine_rhs one after the other. A layout of 1,300 cones (several chunks; dims 3 in runs broken by
// dims 2, 5 and 9, so that chunks and 4-cone runs do not line up) and two orthant rows. Variant 1: each
// cone's rows on two of the three columns ({0, 1} or {1, 2}, switching every 49 cones), with the
// backend's 4-cone groups (which then end past chunk boundaries).
class SocpTerminationLayout : public ::testing::TestWithParam<int> {};
TEST_P(SocpTerminationLayout, ScalingInTheStepPassEqualsTheScalingPass) {
  const int variant = GetParam();
  std::mt19937_64 rng(13);
  std::normal_distribution<double> N(0.0, 1.0);
  std::vector<int> dims;
  for (int j = 0; j < 1300; ++j) dims.push_back(j % 97 == 5 ? 5 : j % 89 == 7 ? 2 : j % 211 == 3 ? 9 : 3);
  Problem Q;
  Q.num_nonneg = 2;
  Q.soc_dims = dims;
  int m = 2;
  for (int q : dims) m += q;
  const int n = 3;
  std::vector<Eigen::Triplet<double>> t;
  std::vector<int> cone_of(m, -1);
  for (int j = 0, o = 2; j < static_cast<int>(dims.size()); o += dims[j], ++j)
    for (int i = o; i < o + dims[j]; ++i) cone_of[i] = j;
  for (int i = 0; i < m; ++i) {
    // Variant 0: two entries per row, the skipped column cycling (every cone on 3 columns). Variant 1:
    // column 2 (cones 0-48, 98-146, ...) or 0 skipped on every row of a cone.
    const int skip = variant == 0 || cone_of[i] < 0 ? i % n : (cone_of[i] / 49) % 2 == 0 ? 2 : 0;
    for (int c = 0; c < n; ++c)
      if (c != skip) t.emplace_back(i, c, N(rng));
  }
  Q.G.resize(m, n);
  Q.G.setFromTriplets(t.begin(), t.end());
  Q.h = Eigen::VectorXd::NullaryExpr(m, [&]() { return N(rng); });
  Q.c = Eigen::VectorXd::NullaryExpr(n, [&]() { return N(rng); });
  Q.A.resize(0, n);
  Q.b.resize(0);
  const ScaledProblem P = equilibrate(Q, 3);
  const ConeLayout& K = P.cones;
  const auto backend = make_cholmod_backend(P, 1e-13);
  const DenseGroups* groups = variant == 1 ? backend->dense_groups() : nullptr;
  if (variant == 1) {
    ASSERT_NE(groups, nullptr);
    int grouped = 0;
    bool past_chunk = false;  // a group that starts before a multiple of 1,024 cones and ends after it
    for (const auto& run : groups->runs) {
      grouped += 4 * run.ngroups;
      for (int g = 0; g < run.ngroups; ++g) past_chunk |= (run.soc0 + 4 * g) / 1024 != (run.soc0 + 4 * g + 3) / 1024;
    }
    ASSERT_GE(grouped, 1000);
    ASSERT_TRUE(past_chunk);
  }
  // A point strictly inside K after the step (z0, s0 inside, small steps).
  auto interior = [&]() {
    Eigen::VectorXd u(m);
    for (int i = 0; i < K.num_nonneg; ++i) u[i] = 1.0 + std::abs(N(rng));
    for (int j = 0; j < K.num_soc(); ++j) {
      const int o = K.soc_offsets[j], q = K.soc_dims[j];
      for (int i = 1; i < q; ++i) u[o + i] = N(rng);
      u[o] = u.segment(o + 1, q - 1).norm() + 0.5 + std::abs(N(rng));
    }
    return u;
  };
  const Eigen::VectorXd z0 = interior(), s0 = interior();
  const Eigen::VectorXd dz = 0.01 * Eigen::VectorXd::NullaryExpr(m, [&]() { return N(rng); });
  const Eigen::VectorXd ds = 0.01 * Eigen::VectorXd::NullaryExpr(m, [&]() { return N(rng); });
  const Eigen::VectorXd x = Eigen::VectorXd::NullaryExpr(n, [&]() { return N(rng); }), y(0);
  const double alpha = 0.8, tau = 1.1, kappa = 0.3;

  const Eigen::VectorXd za = z0 + alpha * dz, sa = s0 + alpha * ds;
  Eigen::VectorXd rza(m), qza(m);
  HsdeResiduals ra(rza.data(), m);
  hsde_residuals(P, x, y, za, sa, tau, kappa, ra, groups);
  NtScaling Wa;
  ASSERT_TRUE(compute_nt_scaling_and_affine_rhs(K, sa, za, ra.rz, Wa, qza));

  Eigen::VectorXd zb = z0, sb = s0, rzb(m), qzb(m);
  HsdeResiduals rb(rzb.data(), m);
  NtScaling Wb;
  bool ok = false;
  ASSERT_TRUE(step_residuals_and_scaling(P, x, y, ConeStep{zb.data(), sb.data(), dz.data(), ds.data(), alpha}, zb, sb,
                                         tau, kappa, rb, Wb, qzb, ok, groups));
  ASSERT_TRUE(ok);
  EXPECT_TRUE(bits_equal(za, zb));
  EXPECT_TRUE(bits_equal(sa, sb));
  EXPECT_TRUE(bits_equal(rza, rzb));
  EXPECT_TRUE(bits_equal(qza, qzb));
  EXPECT_TRUE(bits_equal(Wa.orth_w, Wb.orth_w));
  for (auto f : {&NtScaling::eta, &NtScaling::inv_eta, &NtScaling::inv_1pa, &NtScaling::wbar, &NtScaling::lambda})
    EXPECT_TRUE(bits_equal(Eigen::VectorXd(Wa.*f), Eigen::VectorXd(Wb.*f)));
  EXPECT_EQ(ra.sz, rb.sz);
  EXPECT_EQ(ra.gs2, rb.gs2);

  // A step that leaves the cone: no scaling.
  Eigen::VectorXd zc = z0, sc = s0, rzc(m), qzc(m), far = ds;
  far[K.soc_offsets[700]] = -1e3;  // the bound of cone 700 far below zero after the step
  HsdeResiduals rc(rzc.data(), m);
  NtScaling Wc;
  ASSERT_TRUE(step_residuals_and_scaling(P, x, y, ConeStep{zc.data(), sc.data(), dz.data(), far.data(), alpha}, zc, sc,
                                         tau, kappa, rc, Wc, qzc, ok, groups));
  EXPECT_FALSE(ok);
}
INSTANTIATE_TEST_SUITE_P(RowByRowAndGrouped, SocpTerminationLayout, ::testing::Values(0, 1));
