// The full sparse KKT path (kkt_sparse.cpp): its Newton solves against the dense reference backend and
// the unreduced system (small cones as dense W^2 blocks, a large cone expanded into two extra rows),
// the structural choice between it and the normal equations, and whole solves: both paths forced on
// the CBF test problems, and CBLIB instances (tests/data/socp/cblib, copied from the shared case set)
// against the optima of /work/shared/socp-cases/README.md.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>

#include "designer/io/cbf.h"
#include "designer/socp/equilibration.h"
#include "designer/socp/kkt.h"
#include "designer/socp/solver.h"
#include "socp_test_util.h"

using namespace scantwin::socp;

namespace {
std::string data(const std::string& f) { return std::string(SCANTWIN_TEST_DATA) + "/socp/" + f; }

Eigen::VectorXd random_interior(const ConeLayout& K, std::mt19937_64& rng, double spread) {
  std::normal_distribution<double> N(0.0, 1.0);
  std::uniform_real_distribution<double> U(0.05, 1.0);
  Eigen::VectorXd u(K.num_rows);
  for (int i = 0; i < K.num_nonneg; ++i) u[i] = std::exp(spread * N(rng));
  for (int j = 0; j < K.num_soc(); ++j) {
    const int o = K.soc_offsets[j], q = K.soc_dims[j];
    for (int i = 1; i < q; ++i) u[o + i] = N(rng);
    // Close to the boundary for large spreads (margin down to e^-spread): a badly conditioned W.
    u[o] = u.segment(o + 1, q - 1).norm() + U(rng) * std::exp(-spread * U(rng));
  }
  return u;
}

// A random interior scaling W (spread: how close to the boundary), both systems factored with it, and
// a random right-hand side (rx, ry, rz sized by the caller).
void factor_both_random(const ScaledProblem& P, std::mt19937_64& rng, double spread, KktSystem& ks, KktSystem& kd,
                        NtScaling& W, Eigen::VectorXd& rx, Eigen::VectorXd& ry, Eigen::VectorXd& rz) {
  std::normal_distribution<double> N(0.0, 1.0);
  ASSERT_TRUE(compute_nt_scaling(P.cones, random_interior(P.cones, rng, spread), random_interior(P.cones, rng, spread),
                                 W));
  ASSERT_TRUE(ks.factor(W));
  ASSERT_TRUE(kd.factor(W));
  for (auto* r : {&rx, &ry, &rz})
    for (Eigen::Index i = 0; i < r->size(); ++i) (*r)[i] = N(rng);
}

// A random problem with an orthant, cones of dimension 3 and 4 (dense W^2 blocks in the KKT matrix) and
// one of dimension 40 (expanded), with equality rows.
Problem random_problem(std::mt19937_64& rng, int n, int p) {
  std::normal_distribution<double> N(0.0, 1.0);
  std::bernoulli_distribution keep(0.3);
  const int l = 4;
  const std::vector<int> socs = {3, 4, 40, 3};
  int m = l;
  for (int q : socs) m += q;
  Eigen::MatrixXd A(p, n), G(m, n);
  for (int i = 0; i < p; ++i)
    for (int j = 0; j < n; ++j) A(i, j) = keep(rng) ? N(rng) : 0.0;
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < n; ++j) G(i, j) = keep(rng) ? N(rng) : 0.0;
  for (int j = 0; j < n; ++j) G(j % m, j) += 1.0;  // no empty column
  Eigen::VectorXd c = Eigen::VectorXd::NullaryExpr(n, [&]() { return N(rng); });
  Eigen::VectorXd b = Eigen::VectorXd::NullaryExpr(p, [&]() { return N(rng); });
  Eigen::VectorXd h = Eigen::VectorXd::NullaryExpr(m, [&]() { return N(rng); });
  return socp_test::make_problem(c, A, b, G, h, l, socs);
}
}  // namespace

TEST(SocpKktPath, NewtonSolvesAgreeWithDenseReferenceAndUnreducedSystem) {
  std::mt19937_64 rng(23);
  std::normal_distribution<double> N(0.0, 1.0);
  for (int shape = 0; shape < 3; ++shape) {
    const Problem Pin = random_problem(rng, 12 + 5 * shape, 2 + shape);
    const ScaledProblem P = equilibrate(Pin, 0);
    const int n = Pin.num_variables(), p = Pin.num_equalities(), m = Pin.num_cone_rows();
    auto sparse = make_sparse_kkt_backend(P, 1e-8);
    auto dense = make_dense_backend(P, 0.0);
    KktSystem ks(P, *sparse, 10), kd(P, *dense, 3);
    for (int trial = 0; trial < 10; ++trial) {
      const double spread = trial < 5 ? 1.0 : 6.0;  // well and badly conditioned scalings
      NtScaling W;
      Eigen::VectorXd rx(n), ry(p), rz(m), sx, sy, sz, dx, dy, dz;
      ASSERT_NO_FATAL_FAILURE(factor_both_random(P, rng, spread, ks, kd, W, rx, ry, rz));
      ASSERT_TRUE(ks.solve(rx, ry, rz, sx, sy, sz) && kd.solve(rx, ry, rz, dx, dy, dz));
      const double tol = trial < 5 ? 1e-9 : 1e-6;
      EXPECT_LE((sx - dx).norm(), tol * (1.0 + dx.norm())) << "shape " << shape << " trial " << trial;
      EXPECT_LE((sy - dy).norm(), tol * (1.0 + dy.norm())) << "shape " << shape << " trial " << trial;
      EXPECT_LE((sz - dz).norm(), tol * (1.0 + dz.norm())) << "shape " << shape << " trial " << trial;
      // The unreduced system with W^2 applied from W's arithmetic form (no expansion, no regularization).
      Eigen::VectorXd w2;
      apply_w2(P.cones, W, sz, w2);
      const Eigen::MatrixXd Ad(P.A), Gd(P.Gr);
      const double rhs = 1.0 + std::max({rx.lpNorm<Eigen::Infinity>(), ry.lpNorm<Eigen::Infinity>(),
                                         rz.lpNorm<Eigen::Infinity>()});
      EXPECT_LE((Ad.transpose() * sy + Gd.transpose() * sz - rx).lpNorm<Eigen::Infinity>(), 1e-10 * rhs);
      EXPECT_LE((Ad * sx - ry).lpNorm<Eigen::Infinity>(), 1e-10 * rhs);
      EXPECT_LE((Gd * sx - w2 - rz).lpNorm<Eigen::Infinity>(), 1e-10 * rhs);
    }
  }
}

TEST(SocpKktPath, ChoiceFollowsTheStructure) {
  // The CCP: 2 variables under 300 cones of dimension 3, a 2 x 2 normal matrix: normal equations.
  EXPECT_EQ(choose_kkt_path(equilibrate(read_cbf(data("ccp_notch_N100.cbf")), 0)), KktPath::NormalEquations);
  // Cones on the variables with equality rows (nql30: 4,501 variables, 3,680 equalities): the normal
  // matrix is as large as the KKT matrix, so the KKT system.
  EXPECT_EQ(choose_kkt_path(equilibrate(read_cbf(data("cblib/nql30.cbf")), 0)), KktPath::FullKkt);
  // One cone of dimension 2,474 on as many variables: a dense 2,474^2 block in the normal equations.
  EXPECT_EQ(choose_kkt_path(equilibrate(read_cbf(data("cblib/sched_50_50_orig.cbf")), 0)), KktPath::FullKkt);
}

TEST(SocpKktPath, BothPathsSolveTheTestProblems) {
  for (const char* f : {"ccp_notch_N100.cbf", "ccp_notch_N3.cbf", "cvxopt_socp_example.cbf", "ecos_norm.cbf",
                        "ecos_quad_over_lin.cbf", "ecos_sq_norm.cbf", "ecos_sum_sq.cbf",
                        "general/dup_rows_consistent.cbf", "general/qr_con_parabola.cbf", "general/qr_var_amgm.cbf"}) {
    const Problem P = read_cbf(data(f));
    Settings normal, full;
    normal.kkt_path = KktPath::NormalEquations;
    full.kkt_path = KktPath::FullKkt;
    const Result a = solve(P, normal), b = solve(P, full);
    ASSERT_EQ(a.status, Status::Solved) << f << "\n" << a.full_report();
    ASSERT_EQ(b.status, Status::Solved) << f << "\n" << b.full_report();
    EXPECT_NEAR(a.primal_objective, b.primal_objective, 1e-7 * (1.0 + std::abs(a.primal_objective))) << f;
  }
  for (const char* f : {"general/dup_rows_unbounded_1.cbf", "general/dup_rows_unbounded_2.cbf"}) {
    Settings full;
    full.kkt_path = KktPath::FullKkt;
    EXPECT_EQ(solve(read_cbf(data(f)), full).status, Status::DualInfeasible) << f;
  }
}

TEST(SocpKktPath, RandomProblemsWithALargeConeMeetTheirKktConditions) {
  // Problems built around a known primal-dual optimal pair (as test_random.cpp), with the 40-dim cone of
  // random_problem: the optimum and the KKT conditions from the data, not from the solver.
  std::mt19937_64 rng(2323);
  std::normal_distribution<double> N(0.0, 1.0);
  for (int rep = 0; rep < 6; ++rep) {
    Problem P = random_problem(rng, 15 + 3 * rep, 2);
    const ConeLayout K(P.num_nonneg, P.soc_dims);
    // Complementary s, z: each block either s on the boundary with z = its reflection, or one of them 0.
    Eigen::VectorXd s = Eigen::VectorXd::Zero(K.num_rows), z = s;
    for (int i = 0; i < K.num_nonneg; ++i) (i % 2 ? s : z)[i] = std::exp(N(rng));
    for (int j = 0; j < K.num_soc(); ++j) {
      const int o = K.soc_offsets[j], q = K.soc_dims[j];
      Eigen::VectorXd u(q - 1);
      for (int i = 0; i < q - 1; ++i) u[i] = N(rng);
      u.normalize();
      const double a = std::exp(N(rng)), b = std::exp(N(rng));
      s[o] = a;
      s.segment(o + 1, q - 1) = a * u;
      z[o] = b;
      z.segment(o + 1, q - 1) = -b * u;
    }
    Eigen::VectorXd x = Eigen::VectorXd::NullaryExpr(P.num_variables(), [&]() { return N(rng); });
    Eigen::VectorXd y = Eigen::VectorXd::NullaryExpr(P.num_equalities(), [&]() { return N(rng); });
    P.b = P.A * x;
    P.h = P.G * x + s;
    P.c = -(Eigen::MatrixXd(P.A).transpose() * y) - Eigen::MatrixXd(P.G).transpose() * z;
    const double optimum = P.c.dot(x);
    Settings full;
    full.kkt_path = KktPath::FullKkt;
    const Result r = solve(P, full);
    ASSERT_EQ(r.status, Status::Solved) << "rep " << rep << "\n" << r.full_report();
    EXPECT_NEAR(r.primal_objective, optimum, 1e-6 * std::max(1.0, std::abs(optimum))) << "rep " << rep;
    const auto e = socp_test::kkt_errors(P, r);
    const double scale = 1.0 + P.h.norm() + P.c.norm() + P.b.norm();
    EXPECT_LE(e.primal_eq, 1e-7 * scale) << "rep " << rep;
    EXPECT_LE(e.primal_cone, 1e-7 * scale) << "rep " << rep;
    EXPECT_LE(e.dual, 1e-7 * scale) << "rep " << rep;
    EXPECT_GE(e.s_margin, -1e-9) << "rep " << rep;
    EXPECT_GE(e.z_margin, -1e-9) << "rep " << rep;
  }
}

// CBLIB instances at the default 1e-8 (the solver chooses the KKT path for all of them). References:
// /work/shared/socp-cases/README.md (nql30: an upper bound; chainsing, qssp30: optima).
TEST(SocpKktPath, CblibInstancesSolvedToTheirReference) {
  struct Case {
    const char* file;
    double ref;
    bool upper_bound;
  };
  for (const Case& c : {Case{"cblib/nql30.cbf", -0.946028490603544, true},
                        Case{"cblib/chainsing_1000_1.cbf", 30.18015748754364, false},
                        Case{"cblib/qssp30.cbf", -6.496675733652049, false}}) {
    const Result r = solve(read_cbf(data(c.file)));
    ASSERT_EQ(r.status, Status::Solved) << c.file << "\n" << r.full_report();
    const double err = (r.primal_objective - c.ref) / std::max(1.0, std::abs(c.ref));
    if (c.upper_bound)
      EXPECT_LE(err, 1e-7) << c.file;
    else
      EXPECT_LE(std::abs(err), 1e-7) << c.file;
  }
}

namespace {
// nb's shape: cones of dimension 3 on the variables (G = -I, s = x) and p dense equality rows, each on
// every variable, so that every x column of the factor meets all of them and its trailing columns are
// one dense block (kkt_sparse.cpp, numeric_dense_tail).
Problem dense_rows_problem(std::mt19937_64& rng, int cones, int p) {
  std::normal_distribution<double> N(0.0, 1.0);
  const int n = 3 * cones;
  Eigen::MatrixXd A(p, n);
  for (int i = 0; i < p; ++i)
    for (int j = 0; j < n; ++j) A(i, j) = N(rng);
  const Eigen::MatrixXd G = -Eigen::MatrixXd::Identity(n, n);
  const std::vector<int> socs(cones, 3);
  return socp_test::make_problem(Eigen::VectorXd::Zero(n), A, Eigen::VectorXd::Zero(p), G, Eigen::VectorXd::Zero(n),
                                 0, socs);
}
}  // namespace

TEST(SocpKktPath, DenseTrailingBlockSolvesAgreeWithDenseReference) {
  std::mt19937_64 rng(2324);
  std::normal_distribution<double> N(0.0, 1.0);
  const Problem Pin = dense_rows_problem(rng, 60, 40);
  const ScaledProblem P = equilibrate(Pin, 0);
  const int n = Pin.num_variables(), p = Pin.num_equalities(), m = Pin.num_cone_rows();
  auto sparse = make_sparse_kkt_backend(P, 1e-8);
  ASSERT_GE(sparse->dense_tail_columns(), 40);  // the shape this test is for
  auto dense = make_dense_backend(P, 0.0);
  KktSystem ks(P, *sparse, 10), kd(P, *dense, 3);
  for (int trial = 0; trial < 6; ++trial) {
    const double spread = trial < 3 ? 1.0 : 6.0;
    NtScaling W;
    Eigen::VectorXd rx(n), ry(p), rz(m), sx, sy, sz, dx, dy, dz;
    ASSERT_NO_FATAL_FAILURE(factor_both_random(P, rng, spread, ks, kd, W, rx, ry, rz));
    ASSERT_TRUE(ks.solve(rx, ry, rz, sx, sy, sz) && kd.solve(rx, ry, rz, dx, dy, dz));
    const double tol = trial < 3 ? 1e-9 : 1e-6;
    // The factorization alone (no refinement, which would hide a wrong factor): within what the static
    // regularization 1e-8 leaves, for the well-conditioned scalings.
    Eigen::VectorXd ux, uy, uz(m);
    ASSERT_TRUE(sparse->solve_once(rx, ry, rz, ux, uy, uz));
    if (trial < 3) {
      EXPECT_LE((ux - dx).norm(), 1e-6 * (1.0 + dx.norm())) << "trial " << trial;
      EXPECT_LE((uz - dz).norm(), 1e-6 * (1.0 + dz.norm())) << "trial " << trial;
    }
    EXPECT_LE((sx - dx).norm(), tol * (1.0 + dx.norm())) << "trial " << trial;
    EXPECT_LE((sy - dy).norm(), tol * (1.0 + dy.norm())) << "trial " << trial;
    EXPECT_LE((sz - dz).norm(), tol * (1.0 + dz.norm())) << "trial " << trial;
  }
}

TEST(SocpKktPath, DenseTrailingBlockWholeSolveMeetsItsKnownOptimum) {
  // Built around a known primal-dual pair (as RandomProblemsWithALargeConeMeetTheirKktConditions): x on
  // the boundary of half of the cones with z its reflection, 0 in the others with z interior.
  std::mt19937_64 rng(2325);
  std::normal_distribution<double> N(0.0, 1.0);
  Problem P = dense_rows_problem(rng, 60, 40);
  const int n = P.num_variables();
  Eigen::VectorXd x = Eigen::VectorXd::Zero(n), z = Eigen::VectorXd::Zero(n);
  for (int j = 0; j < 60; ++j) {
    const double ang = N(rng), a = std::exp(N(rng)), b = std::exp(N(rng));
    if (j % 2) {
      x.segment(3 * j, 3) << a, a * std::cos(ang), a * std::sin(ang);
      z.segment(3 * j, 3) << b, -b * std::cos(ang), -b * std::sin(ang);
    } else {
      z.segment(3 * j, 3) << 2.0 * b, b * std::cos(ang), b * std::sin(ang);
    }
  }
  const Eigen::VectorXd y = Eigen::VectorXd::NullaryExpr(P.num_equalities(), [&]() { return N(rng); });
  P.b = P.A * x;
  P.c = -(Eigen::MatrixXd(P.A).transpose() * y) + z;  // G = -I: c + A'y + G'z = 0
  const double optimum = P.c.dot(x);
  Settings full;
  full.kkt_path = KktPath::FullKkt;
  const Result r = solve(P, full);
  ASSERT_EQ(r.status, Status::Solved) << r.full_report();
  EXPECT_NEAR(r.primal_objective, optimum, 1e-7 * std::max(1.0, std::abs(optimum)));
  const auto e = socp_test::kkt_errors(P, r);
  const double scale = 1.0 + P.h.norm() + P.c.norm() + P.b.norm();
  EXPECT_LE(e.primal_eq, 1e-7 * scale);
  EXPECT_LE(e.dual, 1e-7 * scale);
  EXPECT_GE(e.s_margin, -1e-9);
  EXPECT_GE(e.z_margin, -1e-9);
}
