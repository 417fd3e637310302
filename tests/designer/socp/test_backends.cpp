// The sparse CHOLMOD normal-equation backend against the dense reference backend (full KKT, Eigen LU):
// single Newton solves at random NT scalings (checked also against the unreduced system directly), and
// whole solves.
#include <gtest/gtest.h>

#include <cstring>
#include <random>

#include "designer/io/cbf.h"
#include "designer/socp/equilibration.h"
#include "designer/socp/kkt.h"
#include "designer/socp/solver.h"
#include "socp_test_util.h"

using namespace scantwin::socp;

namespace {
Eigen::VectorXd random_interior(const ConeLayout& K, std::mt19937_64& rng) {
  std::normal_distribution<double> N(0.0, 1.0);
  std::uniform_real_distribution<double> U(0.05, 1.0);
  Eigen::VectorXd u(K.num_rows);
  for (int i = 0; i < K.num_nonneg; ++i) u[i] = std::exp(2.0 * N(rng));
  for (int j = 0; j < K.num_soc(); ++j) {
    const int o = K.soc_offsets[j], q = K.soc_dims[j];
    for (int i = 1; i < q; ++i) u[o + i] = N(rng);
    u[o] = u.segment(o + 1, q - 1).norm() + U(rng);
  }
  return u;
}
}  // namespace

TEST(SocpBackends, NewtonSolvesAgreeWithDenseReferenceAndUnreducedSystem) {
  const Problem Praw = read_cbf(std::string(SCANTWIN_TEST_DATA) + "/socp/cvxopt_socp_example.cbf");
  // Add an equality row so the quasidefinite (A) block is exercised.
  Problem Pin = Praw;
  Eigen::MatrixXd A(1, 3);
  A << 1.0, 2.0, -1.0;
  Pin.A = A.sparseView();
  Pin.b = Eigen::VectorXd::Constant(1, 0.5);
  const ScaledProblem P = equilibrate(Pin, 0);
  auto sparse = make_cholmod_backend(P, 0.0);
  auto dense = make_dense_backend(P, 0.0);
  KktSystem ks(P, *sparse, 3), kd(P, *dense, 0);
  std::mt19937_64 rng(5);
  std::normal_distribution<double> N(0.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    NtScaling W;
    ASSERT_TRUE(compute_nt_scaling(P.cones, random_interior(P.cones, rng), random_interior(P.cones, rng), W));
    ASSERT_TRUE(ks.factor(W));
    ASSERT_TRUE(kd.factor(W));
    Eigen::VectorXd rx(3), ry(1), rz(P.cones.num_rows);
    for (int i = 0; i < 3; ++i) rx[i] = N(rng);
    ry[0] = N(rng);
    for (int i = 0; i < rz.size(); ++i) rz[i] = N(rng);
    Eigen::VectorXd sx, sy, sz, dx, dy, dz;
    ASSERT_TRUE(ks.solve(rx, ry, rz, sx, sy, sz));
    ASSERT_TRUE(kd.solve(rx, ry, rz, dx, dy, dz));
    EXPECT_LE((sx - dx).norm(), 1e-9 * (1.0 + dx.norm()));
    EXPECT_LE((sy - dy).norm(), 1e-9 * (1.0 + dy.norm()));
    EXPECT_LE((sz - dz).norm(), 1e-9 * (1.0 + dz.norm()));
    // Unreduced residual, with the dense W^2 built here from W applied twice.
    Eigen::VectorXd w2;
    apply_w2(P.cones, W, sz, w2);
    const Eigen::MatrixXd Ad(P.A), Gd(P.Gr);
    EXPECT_LE((Ad.transpose() * sy + Gd.transpose() * sz - rx).norm(), 1e-9 * (1.0 + rx.norm()));
    EXPECT_LE((Ad * sx - ry).norm(), 1e-9);
    EXPECT_LE((Gd * sx - w2 - rz).norm(), 1e-9 * (1.0 + rz.norm()));
  }
}

TEST(SocpBackends, WholeSolvesAgree) {
  for (const char* f : {"ccp_notch_N100.cbf", "cvxopt_socp_example.cbf", "ecos_sq_norm.cbf", "ecos_sum_sq.cbf"}) {
    const Problem P = read_cbf(std::string(SCANTWIN_TEST_DATA) + "/socp/" + f);
    Settings dense;
    dense.dense_reference_backend = true;
    const Result a = solve(P), b = solve(P, dense);
    ASSERT_EQ(a.status, Status::Solved) << f;
    ASSERT_EQ(b.status, Status::Solved) << f;
    EXPECT_NEAR(a.primal_objective, b.primal_objective, 1e-8 * (1.0 + std::abs(a.primal_objective))) << f;
    EXPECT_LE((a.x - b.x).norm(), 1e-5 * (1.0 + a.x.norm())) << f;
  }
}

// factor(W, &rz) takes the reduction of rz in the factorization pass for the next solve with rz's
// storage (the predictor's right-hand side, solver.cpp): that solve must give the same bits as one
// after a plain factor(W); a later solve with the same storage but new contents must not reuse it.
TEST(SocpBackends, RightHandSideTakenInTheFactorizationGivesTheSameSolve) {
  const Problem Pin = read_cbf(std::string(SCANTWIN_TEST_DATA) + "/socp/ccp_notch_N100.cbf");  // CCP-shaped
  const ScaledProblem P = equilibrate(Pin, 3);
  const int n = static_cast<int>(P.c.size()), p = static_cast<int>(P.b.size());
  auto a = make_cholmod_backend(P, 1e-13);
  auto b = make_cholmod_backend(P, 1e-13);
  std::mt19937_64 rng(11);
  std::normal_distribution<double> N(0.0, 1.0);
  for (int trial = 0; trial < 5; ++trial) {
    NtScaling W;
    ASSERT_TRUE(compute_nt_scaling(P.cones, random_interior(P.cones, rng), random_interior(P.cones, rng), W));
    Eigen::VectorXd rx(n), ry(p), rz(P.cones.num_rows);
    for (auto* v : {&rx, &ry, &rz})
      for (Eigen::Index i = 0; i < v->size(); ++i) (*v)[i] = N(rng);
    const VecIn rz_in(rz);
    ASSERT_TRUE(a->factor(W));
    ASSERT_TRUE(b->factor(W, &rz_in));
    Eigen::VectorXd ax, ay, az(rz.size()), bx, by, bz(rz.size());
    ASSERT_TRUE(a->solve_once(rx, ry, rz, ax, ay, az));
    ASSERT_TRUE(b->solve_once(rx, ry, rz, bx, by, bz));
    EXPECT_EQ(0, std::memcmp(ax.data(), bx.data(), sizeof(double) * n));
    EXPECT_EQ(0, std::memcmp(az.data(), bz.data(), sizeof(double) * az.size()));
    // New contents in the same storage: b must take the reduction again (a did not reuse anything).
    for (Eigen::Index i = 0; i < rz.size(); ++i) rz[i] = N(rng);
    ASSERT_TRUE(a->solve_once(rx, ry, rz, ax, ay, az));
    ASSERT_TRUE(b->solve_once(rx, ry, rz, bx, by, bz));
    EXPECT_EQ(0, std::memcmp(ax.data(), bx.data(), sizeof(double) * n));
    EXPECT_EQ(0, std::memcmp(az.data(), bz.data(), sizeof(double) * az.size()));
  }
}
