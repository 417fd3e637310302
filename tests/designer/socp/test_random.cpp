// Random feasible SOCPs with an optimum known by construction (seeded): pick x*, y* and complementary
// s*, z* in K (per cone: s interior & z = 0, z interior & s = 0, or both on the boundary with s'z = 0),
// then set b = A x*, h = G x* + s*, c = -A'y* - G'z*. (x*, y*, z*, s*) satisfies the KKT conditions, so the
// optimal value is c'x*, independently of any solver. The solver's answer is checked against it and
// against the KKT conditions computed here.
#include <gtest/gtest.h>

#include <random>

#include "designer/socp/solver.h"
#include "socp_test_util.h"

using namespace scantwin::socp;
using socp_test::kkt_errors;

namespace {

struct Generated {
  Problem P;
  double optimum;
};

Generated generate(std::mt19937_64& rng, int n, int p, int l, const std::vector<int>& socs, double density) {
  std::normal_distribution<double> N(0.0, 1.0);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  int m = l;
  for (int q : socs) m += q;
  Eigen::MatrixXd A(p, n), G(m, n);
  for (int i = 0; i < p; ++i)
    for (int j = 0; j < n; ++j) A(i, j) = N(rng);
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < n; ++j) G(i, j) = U(rng) < density ? N(rng) : 0.0;
  for (int j = 0; j < n; ++j) G(j % m, j) += 1.0;  // no empty column
  Eigen::VectorXd x(n), y(p), s = Eigen::VectorXd::Zero(m), z = Eigen::VectorXd::Zero(m);
  for (int j = 0; j < n; ++j) x[j] = N(rng);
  for (int i = 0; i < p; ++i) y[i] = N(rng);
  for (int i = 0; i < l; ++i) (U(rng) < 0.5 ? s[i] : z[i]) = 0.1 + U(rng);
  int o = l;
  for (int q : socs) {
    const double pick = U(rng);
    Eigen::VectorXd u(q - 1);
    for (int i = 0; i < q - 1; ++i) u[i] = N(rng);
    if (q > 1) u /= u.norm();
    if (pick < 0.3 || q == 1) {  // s interior, z = 0
      s[o] = 1.0 + U(rng);
      if (q > 1) s.segment(o + 1, q - 1) = 0.5 * U(rng) * u;
    } else if (pick < 0.6) {  // z interior, s = 0
      z[o] = 1.0 + U(rng);
      z.segment(o + 1, q - 1) = 0.5 * U(rng) * u;
    } else {  // both on the boundary, opposite rays: s = a (1, u), z = b (1, -u)
      const double a = 0.2 + U(rng), bb = 0.2 + U(rng);
      s[o] = a;
      s.segment(o + 1, q - 1) = a * u;
      z[o] = bb;
      z.segment(o + 1, q - 1) = -bb * u;
    }
    o += q;
  }
  Generated g;
  g.P = socp_test::make_problem(-A.transpose() * y - G.transpose() * z, A, A * x, G, G * x + s, l, socs);
  g.optimum = g.P.c.dot(x);
  return g;
}

}  // namespace

TEST(SocpRandom, KnownOptimumAndKktConditions) {
  std::mt19937_64 rng(20240601);
  struct Shape {
    int n, p, l;
    std::vector<int> socs;
    double density;
  };
  const std::vector<Shape> shapes = {{3, 0, 2, {3, 3}, 1.0},          {5, 1, 3, {3, 4, 2}, 0.7},
                                     {10, 2, 5, {3, 3, 3, 5, 6}, 0.5}, {20, 3, 10, {3, 3, 3, 3, 3, 3, 8, 10}, 0.3},
                                     {8, 0, 0, {3, 3, 3, 3, 3, 3}, 0.6}, {30, 5, 20, {4, 4, 4, 4, 12, 3, 3}, 0.25}};
  int count = 0;
  for (const Shape& sh : shapes) {
    for (int rep = 0; rep < 5; ++rep, ++count) {
      const Generated g = generate(rng, sh.n, sh.p, sh.l, sh.socs, sh.density);
      const Result r = solve(g.P);
      ASSERT_EQ(r.status, Status::Solved) << "case " << count << "\n" << r.full_report();
      const double tol = 1e-6 * std::max(1.0, std::abs(g.optimum));
      EXPECT_NEAR(r.primal_objective, g.optimum, tol) << "case " << count;
      EXPECT_NEAR(r.dual_objective, g.optimum, tol) << "case " << count;
      const auto e = kkt_errors(g.P, r);
      const double scale = 1.0 + g.P.h.norm() + g.P.c.norm() + (g.P.b.size() ? g.P.b.norm() : 0.0);
      EXPECT_LE(e.primal_eq, 1e-7 * scale) << "case " << count;
      EXPECT_LE(e.primal_cone, 1e-7 * scale) << "case " << count;
      EXPECT_LE(e.dual, 1e-7 * scale) << "case " << count;
      EXPECT_LE(e.gap, 1e-6 * std::max(1.0, std::abs(g.optimum))) << "case " << count;
      EXPECT_GE(e.s_margin, -1e-12) << "case " << count;
      EXPECT_GE(e.z_margin, -1e-12) << "case " << count;
      EXPECT_LT(r.iterations, 40) << "case " << count;
    }
  }
}

TEST(SocpRandom, EquilibrationOffGivesTheSameOptimum) {
  std::mt19937_64 rng(99);
  for (int rep = 0; rep < 5; ++rep) {
    Generated g = generate(rng, 6, 1, 4, {3, 3, 5}, 0.8);
    // Badly scaled rows and columns: equilibration should not change the answer, only help.
    const double rs = std::pow(10.0, rep - 2);
    g.P.G = g.P.G * rs;
    g.P.h *= rs;
    Settings off;
    off.equilibrate = false;
    const Result a = solve(g.P), b = solve(g.P, off);
    ASSERT_EQ(a.status, Status::Solved) << a.full_report();
    ASSERT_EQ(b.status, Status::Solved) << b.full_report();
    const double tol = 1e-6 * std::max(1.0, std::abs(g.optimum));
    EXPECT_NEAR(a.primal_objective, g.optimum, tol);
    EXPECT_NEAR(b.primal_objective, g.optimum, tol);
  }
}
