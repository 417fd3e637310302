// Cone arithmetic: NT-scaling identities, Jordan algebra, step to the boundary, against definitions and
// brute force (dense matrices built from unit vectors, bisection on membership).
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <random>

#include "designer/socp/cones.h"

using namespace scantwin::socp;

namespace {

// Random point strictly inside K (orthant entries > 0; SOC: u0 = ||u1|| + margin).
Eigen::VectorXd random_interior(const ConeLayout& K, std::mt19937_64& rng, double spread) {
  std::uniform_real_distribution<double> U(-1.0, 1.0), M(0.01, 1.0);
  Eigen::VectorXd u(K.num_rows);
  for (int i = 0; i < K.num_nonneg; ++i) u[i] = std::pow(10.0, spread * U(rng));
  for (int j = 0; j < K.num_soc(); ++j) {
    const int o = K.soc_offsets[j], q = K.soc_dims[j];
    const double scale = std::pow(10.0, spread * U(rng));
    for (int i = 1; i < q; ++i) u[o + i] = scale * U(rng);
    u[o] = u.segment(o + 1, q - 1).norm() + scale * M(rng) * std::pow(10.0, -spread * M(rng));
  }
  return u;
}

// The tests' seeded random data, drawn in the order asked for: points strictly inside K and vectors
// of N(0, 1) entries times a scale.
class Draws {
 public:
  explicit Draws(std::uint64_t seed) : rng_(seed) {}
  Eigen::VectorXd interior(const ConeLayout& K, double spread) { return random_interior(K, rng_, spread); }
  Eigen::VectorXd normal(Eigen::Index size, double scale = 1.0) {
    Eigen::VectorXd v(size);
    for (Eigen::Index i = 0; i < size; ++i) v[i] = scale * N_(rng_);
    return v;
  }

 private:
  std::mt19937_64 rng_;
  std::normal_distribution<double> N_{0.0, 1.0};
};

Eigen::MatrixXd dense_operator(const ConeLayout& K, const NtScaling& W,
                               void (*op)(const ConeLayout&, const NtScaling&, const Eigen::VectorXd&,
                                          Eigen::VectorXd&)) {
  Eigen::MatrixXd M(K.num_rows, K.num_rows);
  Eigen::VectorXd e, col;
  for (int i = 0; i < K.num_rows; ++i) {
    e = Eigen::VectorXd::Unit(K.num_rows, i);
    op(K, W, e, col);
    M.col(i) = col;
  }
  return M;
}

}  // namespace

TEST(SocpCones, NesterovToddScalingIdentities) {
  std::mt19937_64 rng(42);
  const ConeLayout K(3, {1, 2, 3, 5, 8});
  for (int trial = 0; trial < 50; ++trial) {
    const Eigen::VectorXd s = random_interior(K, rng, 3.0), z = random_interior(K, rng, 3.0);
    NtScaling W;
    ASSERT_TRUE(compute_nt_scaling(K, s, z, W));
    Eigen::VectorXd Wz, Winvs, W2z;
    apply_w(K, W, z, Wz);
    apply_winv(K, W, s, Winvs);
    apply_w2(K, W, z, W2z);
    const double sc = std::max(s.norm(), 1.0);
    // Defining property of the NT scaling point: W z = W^{-1} s = lambda, i.e. W^2 z = s.
    EXPECT_LE((Wz - W.lambda).norm(), 1e-10 * std::max(1.0, W.lambda.norm()));
    EXPECT_LE((Winvs - W.lambda).norm(), 1e-10 * std::max(1.0, W.lambda.norm()));
    EXPECT_LE((W2z - s).norm(), 1e-9 * sc);
    // Dense forms: W symmetric, W * W^{-1} = I, W^{-2} = (W^2)^{-1}; per SOC block W J W = eta^2 J.
    const Eigen::MatrixXd Wd = dense_operator(K, W, apply_w), Wi = dense_operator(K, W, apply_winv);
    const Eigen::MatrixXd W2 = dense_operator(K, W, apply_w2), Wi2 = dense_operator(K, W, apply_winv2);
    EXPECT_LE((Wd - Wd.transpose()).norm(), 1e-9 * Wd.norm());
    EXPECT_LE((Wd * Wi - Eigen::MatrixXd::Identity(K.num_rows, K.num_rows)).norm(), 1e-8);
    EXPECT_LE((W2 * Wi2 - Eigen::MatrixXd::Identity(K.num_rows, K.num_rows)).norm(), 1e-6);
    for (int j = 0; j < K.num_soc(); ++j) {
      const int o = K.soc_offsets[j], q = K.soc_dims[j];
      Eigen::MatrixXd J = -Eigen::MatrixXd::Identity(q, q);
      J(0, 0) = 1.0;
      const Eigen::MatrixXd B = Wd.block(o, o, q, q);
      const double eta2 = W.eta[j] * W.eta[j];
      EXPECT_LE((B * J * B - eta2 * J).norm(), 1e-9 * eta2 * q);
    }
    // lambda is inside K (NT scaled point).
    EXPECT_GT(min_cone_margin(K, W.lambda), 0.0);
  }
}

TEST(SocpCones, ScalingRejectsPointsOutsideTheCone) {
  const ConeLayout K(1, {3});
  Eigen::VectorXd s(4), z(4);
  s << 1, 1, 0.5, 0.5;
  z << 1, 1, 2, 0;  // SOC part (1, 2, 0): z0 < ||z1||
  NtScaling W;
  EXPECT_FALSE(compute_nt_scaling(K, s, z, W));
  z << -1, 2, 0, 0;  // negative orthant entry
  EXPECT_FALSE(compute_nt_scaling(K, s, z, W));
}

TEST(SocpCones, JordanDivisionInvertsJordanProduct) {
  Draws draw(7);
  const ConeLayout K(4, {2, 3, 6});
  for (int trial = 0; trial < 30; ++trial) {
    const Eigen::VectorXd lam = draw.interior(K, 1.0), r = draw.normal(K.num_rows);
    Eigen::VectorXd x, back;
    jordan_division(K, lam, r, x);
    jordan_product(K, lam, x, back);
    EXPECT_LE((back - r).norm(), 1e-9 * (1.0 + r.norm()));
  }
  // Hand-computed SOC product: (2,1,0) o (3,0,1) = (6, 2*0 + 3*1, 2*1 + 3*0) = (6, 3, 2).
  const ConeLayout K3(0, {3});
  Eigen::VectorXd u(3), v(3), w;
  u << 2, 1, 0;
  v << 3, 0, 1;
  jordan_product(K3, u, v, w);
  EXPECT_DOUBLE_EQ(w[0], 6.0);
  EXPECT_DOUBLE_EQ(w[1], 3.0);
  EXPECT_DOUBLE_EQ(w[2], 2.0);
}

TEST(SocpCones, MaxStepMatchesBisectionOnMembership) {
  Draws draw(11);
  const ConeLayout K(2, {1, 3, 4});
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::VectorXd u = draw.interior(K, 1.0), d = draw.normal(K.num_rows, 3.0);
    const double t = max_step(K, u, d);
    auto inside = [&](double a) { return min_cone_margin(K, u + a * d) >= 0.0; };
    if (std::isinf(t)) {
      EXPECT_TRUE(inside(1e3));
      continue;
    }
    // Bisection for the first exit from K along the ray (the ray is inside on [0, t*]).
    double lo = 0.0, hi = t * 4.0 + 1.0;
    // shrink hi to the first point outside found by sampling
    const int samples = 4000;
    for (int k = 1; k <= samples; ++k) {
      const double a = hi * k / samples;
      if (!inside(a)) {
        hi = a;
        lo = hi * (k - 1) / k;
        break;
      }
    }
    for (int it = 0; it < 100; ++it) {
      const double mid = 0.5 * (lo + hi);
      (inside(mid) ? lo : hi) = mid;
    }
    EXPECT_NEAR(t, lo, 1e-7 * (1.0 + lo));
  }
}

TEST(SocpCones, MarginAndIdentity) {
  const ConeLayout K(2, {3});
  Eigen::VectorXd u(5);
  u << 0.5, 2.0, 5.0, 3.0, 4.0;  // SOC margin 5 - 5 = 0, orthant min 0.5
  EXPECT_DOUBLE_EQ(min_cone_margin(K, u), 0.0);
  add_identity(K, 1.0, u);  // e = (1, 1 | 1, 0, 0)
  EXPECT_DOUBLE_EQ(u[0], 1.5);
  EXPECT_DOUBLE_EQ(u[2], 6.0);
  EXPECT_DOUBLE_EQ(u[3], 3.0);
  EXPECT_DOUBLE_EQ(min_cone_margin(K, u), 1.0);
  EXPECT_EQ(K.degree(), 3);
}

// The solver keeps z2, dzs and dz in one buffer and u, dss and ds in another (solver.cpp, WorkArena):
// finish_direction and corrector_rhs_z must give, with their outputs on their inputs' storage, the same
// bits as with separate buffers. The layout mixes orthant rows, runs of four 3-dim cones (the 4-lane
// path), single 3-dim cones, and cones above the stack size of the general path (dims 9 and 12).
TEST(SocpCones, DirectionPassesAllowOutputsOnTheirInputs) {
  const ConeLayout K(3, {3, 3, 3, 3, 3, 3, 3, 3, 5, 3, 12, 3, 3, 3, 3, 9, 3, 2, 3, 3, 3, 3});
  Draws draw(20261213);
  const Eigen::VectorXd s = draw.interior(K, 2.0), z = draw.interior(K, 2.0);
  NtScaling W;
  ASSERT_TRUE(compute_nt_scaling(K, s, z, W));
  const Eigen::Index m = K.num_rows;
  const Eigen::VectorXd z2 = draw.normal(m), z1 = draw.normal(m), u = draw.normal(m), rz = draw.normal(m);
  const double dtau = 0.37, cap = 2.0;
  auto bits_equal = [](const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
    return a.size() == b.size() && std::memcmp(a.data(), b.data(), sizeof(double) * a.size()) == 0;
  };

  // Predictor: u = -lambda (null), stores dzs and dss only.
  Eigen::VectorXd dz(m), dzs(m), dss(m);
  const double t_ref = finish_direction(K, W, z2, z1, dtau, nullptr, dz, dzs, dss, nullptr, cap, false, true);
  Eigen::VectorXd A = z2, B(m);
  const double t_alias = finish_direction(K, W, A, z1, dtau, nullptr, A, A, B, nullptr, cap, false, true);
  EXPECT_EQ(t_ref, t_alias);
  EXPECT_TRUE(bits_equal(A, dzs));
  EXPECT_TRUE(bits_equal(B, dss));
  EXPECT_GT(t_ref, 0.0);

  // Corrector right-hand side: u written over a (the predictor's dss).
  Eigen::VectorXd uc(m), qz(m), qz2(m);
  corrector_rhs_z(K, W, dss, dzs, 0.01, rz, 0.8, uc, qz);
  Eigen::VectorXd Ua = dss;
  corrector_rhs_z(K, W, Ua, dzs, 0.01, rz, 0.8, Ua, qz2);
  EXPECT_TRUE(bits_equal(Ua, uc));
  EXPECT_TRUE(bits_equal(qz2, qz));

  // Corrector direction: dz over z2, ds over u; stores dz and ds only.
  Eigen::VectorXd ds(m);
  const double c_ref = finish_direction(K, W, z2, z1, dtau, u.data(), dz, dzs, dss, ds.data(), cap, true, false);
  Eigen::VectorXd Z = z2, Uc = u;
  const double c_alias = finish_direction(K, W, Z, z1, dtau, Uc.data(), Z, Z, Uc, Uc.data(), cap, true, false);
  EXPECT_EQ(c_ref, c_alias);
  EXPECT_TRUE(bits_equal(Z, dz));
  EXPECT_TRUE(bits_equal(Uc, ds));
  // And the direction is what its definition says: dz = z2 + dtau z1, ds = W (u - W dz).
  Eigen::VectorXd Wdz, Wss;
  apply_w(K, W, dz, Wdz);
  apply_w(K, W, Eigen::VectorXd(u - Wdz), Wss);
  EXPECT_LT((dz - (z2 + dtau * z1)).lpNorm<Eigen::Infinity>(), 1e-14 * (1.0 + z2.lpNorm<Eigen::Infinity>()));
  EXPECT_LT((ds - Wss).lpNorm<Eigen::Infinity>(), 1e-12 * (1.0 + Wss.lpNorm<Eigen::Infinity>()));
}
