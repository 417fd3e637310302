// CCP subproblems (eqs. 26-28): inner approximation by brute force, tightness at the linearization point,
// and feasibility + monotone objective of every CCP iterate.
#include <gtest/gtest.h>

#include <random>

#include "designer/core/ccp.h"
#include "test_support.h"

using namespace scantwin;
using namespace scantwin::designer;
namespace ts = scantwin::testing_support;

namespace {
const DesignGrid& public_grid() {
  static const DesignGrid g = [] {
    const auto& c = ts::public_case();
    return make_design_grid(c.plant, c.controller, c.disturbance, 0, ts::kOmegaExpected, Options{});
  }();
  return g;
}

// s = h - G x for each cone; returns t - ||u|| (>= 0: cone holds) per cone.
std::vector<double> cone_slacks(const Subproblem& sp, double rho, double eta) {
  const Eigen::VectorXd s = sp.problem.h - sp.problem.G * Eigen::Vector2d(rho, eta);
  std::vector<double> out;
  int row = sp.problem.num_nonneg;
  for (int dim : sp.problem.soc_dims) {
    EXPECT_EQ(dim, 3);
    out.push_back(s(row) - std::hypot(s(row + 1), s(row + 2)));
    row += dim;
  }
  return out;
}

// The original constraint value |rhs| - lhs (>= 0 holds) of one family at point k, from the paper's formulas.
double original_slack(const DesignGrid& g, double alpha, const ConeTag& tag, double rho, double eta) {
  using cd = std::complex<double>;
  const double w = g.w_rad_s[tag.k], w0 = g.omega_rad_s;
  const cd s(0.0, w);
  const cd Fn = s * s + 2.0 * rho * w0 * s + w0 * w0, Fd = s * s + 2.0 * eta * w0 * s + w0 * w0;
  const cd L0 = g.L0[tag.k];
  switch (tag.family) {
    case 19: return std::abs(L0 * Fn + Fd) - alpha * g.d[tag.k] * std::abs(Fd);                     // eq. 23
    case 20: return std::abs(L0 * Fn + g.sigma * Fd) - g.r_m * std::abs(Fd);                        // eq. 24
    case 21: return std::abs(L0 * Fn + Fd) - g.lambda[tag.k] * std::abs(L0 * Fn / Fd) * std::abs(Fd);  // eq. 25
  }
  ADD_FAILURE() << "unknown family";
  return 0;
}
}  // namespace

TEST(CcpSubproblem, LinearizationIsAnInnerApproximationAndTightAtItsPoint) {
  const DesignGrid& g = public_grid();
  Options o;
  o.constraint_margin = 0.0;  // the exact linearization for this test
  const double alpha = 0.03;
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int checked = 0;
  for (int trial = 0; trial < 4; ++trial) {
    const double rp = 0.05 + 0.9 * u(rng), ep = rp * 0.4 * u(rng);
    const Subproblem sp = build_ccp_subproblem(g, alpha, rp, ep, o);
    ASSERT_EQ(sp.cones.size(), sp.problem.soc_dims.size());
    // Eq. 22 rows.
    ASSERT_EQ(sp.problem.num_nonneg, 3);
    // Tightness: at the linearization point, cone slack and original slack have the same sign (they are
    // the same number up to the cone's positive scale factor).
    const auto at = cone_slacks(sp, rp, ep);
    for (std::size_t j = 0; j < sp.cones.size(); ++j) {
      const double orig = original_slack(g, alpha, sp.cones[j], rp, ep);
      if (std::abs(orig) > 1e-9 * std::abs(g.L0[sp.cones[j].k]) * g.omega_rad_s * g.omega_rad_s) {
        EXPECT_EQ(at[j] >= 0.0, orig >= 0.0) << "family " << sp.cones[j].family << " k " << sp.cones[j].k;
      }
    }
    // Inner approximation, brute force over a grid of (rho, eta): cone holds => original constraint holds.
    for (int i = 0; i <= 20; ++i)
      for (int j = 0; j <= 20; ++j) {
        const double rho = i / 20.0, eta = rho * j / 20.0;
        const auto sl = cone_slacks(sp, rho, eta);
        for (std::size_t c = 0; c < sp.cones.size(); c += 7) {
          if (sl[c] >= 0.0) {
            EXPECT_GE(original_slack(g, alpha, sp.cones[c], rho, eta), -1e-9 * (1.0 + std::abs(g.L0[sp.cones[c].k])) *
                                                                           g.omega_rad_s * g.omega_rad_s);
            ++checked;
          }
        }
      }
  }
  EXPECT_GT(checked, 1000);
}

TEST(CcpSubproblem, ConesAreScaledToUnitData) {
  const DesignGrid& g = public_grid();
  const Subproblem sp = build_ccp_subproblem(g, 0.05, 0.3, 0.05, Options{});
  int row = sp.problem.num_nonneg;
  const Eigen::MatrixXd G = Eigen::MatrixXd(sp.problem.G);
  for (std::size_t c = 0; c < sp.problem.soc_dims.size(); ++c, row += 3) {
    const double big = std::max(sp.problem.h.segment(row, 3).cwiseAbs().maxCoeff(), G.middleRows(row, 3).cwiseAbs().maxCoeff());
    EXPECT_NEAR(big, 1.0, 1e-12);
  }
  // Families present: eq. 19 and 20 at every point, eq. 21 only inside the Gershgorin band.
  int n19 = 0, n20 = 0, n21 = 0;
  for (const auto& t : sp.cones) (t.family == 19 ? n19 : t.family == 20 ? n20 : n21)++;
  EXPECT_EQ(n19, static_cast<int>(g.size()));
  EXPECT_EQ(n20, static_cast<int>(g.size()));
  int in_band = 0;
  for (double l : g.lambda) in_band += l > 0.0;
  EXPECT_EQ(n21, in_band);
  EXPECT_GT(in_band, 100);  // 15..60 Hz on a 1000-point log grid 1..500 Hz
}

TEST(Ccp, EveryIterateIsFeasibleAndRhoIsNondecreasing) {
  const auto& c = ts::public_case();
  const DesignGrid& g = public_grid();
  Options o;
  double rho0 = 0.01, eta0 = 0.001;  // warm-started along alpha, as in the bisection
  for (double alpha : {0.012, 0.03, 0.05}) {
    const CcpResult r = run_ccp(g, alpha, rho0, eta0, o);
    ASSERT_EQ(r.outcome, CcpOutcome::Feasible) << r.note;
    ASSERT_GE(r.iterates.size(), 2u);
    double prev_rho = alpha == 0.012 ? rho0 : 0.0;  // at a new alpha the start may have to give up rho
    for (const auto& it : r.iterates) {
      ASSERT_EQ(it.status, socp::Status::Solved);
      EXPECT_TRUE(it.verified);
      const auto chk = ts::independent_check(c.plant, c.controller, c.disturbance, 0, g.omega_rad_s, it.rho, it.eta, alpha,
                                             o.margins.gm_db, o.margins.pm_deg, o.beta, 0.5, 2.0);
      EXPECT_TRUE(chk.holds(1e-9)) << "alpha " << alpha << " rho " << it.rho << " eta " << it.eta << " worst19 "
                                   << chk.worst19 << " worst20 " << chk.worst20 << " worst21 " << chk.worst21;
      EXPECT_GE(it.rho, prev_rho - 1e-7);  // the previous iterate is feasible for the next subproblem
      // eq. 22 exactly, not to the solver's tolerance (a twin rejects rho = 1 + 1e-10): alpha 0.012
      // has rho on its bound 1.
      EXPECT_LE(it.rho, 1.0);
      EXPECT_GE(it.eta, 0.0);
      EXPECT_LE(g.beta * it.eta, it.rho);
      prev_rho = it.rho;
    }
    rho0 = r.rho;
    eta0 = r.eta;
  }
}

TEST(Ccp, FarTooLargeAlphaIsPrimalInfeasible) {
  const DesignGrid& g = public_grid();
  const CcpResult r = run_ccp(g, 10.0, 0.01, 0.001, Options{});
  EXPECT_EQ(r.outcome, CcpOutcome::Infeasible);
  ASSERT_EQ(r.iterates.size(), 1u);
  EXPECT_EQ(r.iterates[0].status, socp::Status::PrimalInfeasible);
}

// Constraint generation (Options::ccp_constraint_generation) against the full subproblems solved
// directly on the public case: the same (rho, eta) at every CCP step, also where rho = 1 (alpha
// 0.012: a face of optima, for which the full subproblem is solved), and the same infeasibility far
// above alpha*.
TEST(Ccp, ConstraintGenerationGivesTheFullSubproblemsOptimum) {
  const DesignGrid& g = public_grid();
  Options full, gen;
  full.ccp_constraint_generation = false;
  gen.ccp_constraint_generation = true;
  double rho0 = 0.01, eta0 = 0.001;
  for (double alpha : {0.012, 0.03, 0.05, 0.064}) {
    const CcpResult a = run_ccp(g, alpha, rho0, eta0, full);
    const CcpResult b = run_ccp(g, alpha, rho0, eta0, gen);
    ASSERT_EQ(a.outcome, CcpOutcome::Feasible) << a.note;
    ASSERT_EQ(b.outcome, CcpOutcome::Feasible) << b.note;
    ASSERT_EQ(a.iterates.size(), b.iterates.size()) << "alpha " << alpha;
    for (std::size_t i = 0; i < a.iterates.size(); ++i) {
      EXPECT_NEAR(b.iterates[i].rho, a.iterates[i].rho, 1e-7 * std::max(1.0, a.iterates[i].rho)) << alpha << " " << i;
      EXPECT_NEAR(b.iterates[i].eta, a.iterates[i].eta, 1e-6 * std::max(1e-3, a.iterates[i].eta)) << alpha << " " << i;
      EXPECT_TRUE(a.iterates[i].verified);
      EXPECT_TRUE(b.iterates[i].verified);
    }
    std::printf("alpha %.3f: %zu CCP steps, solver %.2f ms full vs %.2f ms with constraint generation\n", alpha,
                a.iterates.size(), 1e3 * a.solve_time_s, 1e3 * b.solve_time_s);
    rho0 = a.rho;
    eta0 = a.eta;
  }
  const CcpResult inf = run_ccp(g, 10.0, 0.01, 0.001, gen);
  EXPECT_EQ(inf.outcome, CcpOutcome::Infeasible);
}

namespace {
// Every row and cone of a CCP subproblem holds at (1, eta) (tolerance 0: exact feasibility).
bool feasible_at_rho_one(const Subproblem& sp, double eta) {
  const Eigen::VectorXd s = sp.problem.h - sp.problem.G * Eigen::Vector2d(1.0, eta);
  for (int r = 0; r < sp.problem.num_nonneg; ++r)
    if (s(r) < -1e-15) return false;
  for (double slack : cone_slacks(sp, 1.0, eta))
    if (slack < 0.0) return false;
  return true;
}
// One end of the face by bisection between a feasible and an infeasible eta (independent of the closed form).
double bisect_face_end(const Subproblem& sp, double inside, double outside) {
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (inside + outside);
    (feasible_at_rho_one(sp, mid) ? inside : outside) = mid;
  }
  return inside;
}
}  // namespace

TEST(Ccp, RhoOneFaceOfAHandMadeProblemIsItsClosedForm) {
  // Variables (rho, eta); rows -eta <= 0, 2 eta - rho <= 0, rho <= 1; cones at rho = 1:
  //   (0.2, 0, eta - 0.1):          |eta - 0.1| <= 0.2          -> [-0.1, 0.3]
  //   (1 - eta, 0.6, 0.5 eta):      (1 - eta)^2 >= 0.36 + eta^2 / 4 and 1 - eta >= 0
  // The second cone's upper end e solves 0.75 e^2 - 2 e + 0.64 = 0: e = (2 - sqrt(4 - 1.92)) / 1.5 = 0.372.
  socp::Problem p;
  p.c = Eigen::Vector2d(-1.0, 0.0);
  p.A.resize(0, 2);
  p.b.resize(0);
  p.num_nonneg = 3;
  p.soc_dims = {3, 3};
  p.h = Eigen::VectorXd::Zero(9);
  p.h << 0.0, 0.0, 1.0, /*cone 1*/ 0.2, 0.0, -0.1, /*cone 2*/ 1.0, 0.6, 0.0;
  Eigen::MatrixXd G = Eigen::MatrixXd::Zero(9, 2);
  G(0, 1) = -1.0;
  G(1, 0) = -1.0;
  G(1, 1) = 2.0;
  G(2, 0) = 1.0;
  G(5, 1) = -1.0;   // s2 = -0.1 + eta
  G(6, 1) = 1.0;    // s0 = 1 - eta
  G(8, 1) = -0.5;   // s2 = 0.5 eta
  p.G = G.sparseView();
  double lo = -1.0, hi = -1.0;
  ASSERT_TRUE(rho_one_face(p, 0.1, lo, hi));
  EXPECT_DOUBLE_EQ(lo, 0.0);  // eta >= 0
  EXPECT_NEAR(hi, 0.3, 1e-15);
  // Without the first cone the second one bounds eta (below 1 / beta = 0.5).
  p.h(3) = 10.0;
  ASSERT_TRUE(rho_one_face(p, 0.1, lo, hi));
  EXPECT_NEAR(hi, (2.0 - std::sqrt(4.0 - 1.92)) / 1.5, 1e-14);
  // A start outside the face is refused, not silently used.
  EXPECT_FALSE(rho_one_face(p, 0.6, lo, hi));
  EXPECT_FALSE(rho_one_face(p, -0.01, lo, hi));
}

TEST(Ccp, RhoOneFaceOfThePublicCaseMatchesBisectionAndTheCcpTakesItsMidpoint) {
  // At alpha = 0.012 the public case's CCP steps end on rho = 1 (see ConstraintGeneration above).
  const DesignGrid& g = public_grid();
  Options full;
  full.ccp_constraint_generation = false;
  const CcpResult r = run_ccp(g, 0.012, 0.01, 0.001, full);
  ASSERT_EQ(r.outcome, CcpOutcome::Feasible) << r.note;
  double rho_prev = 0.01, eta_prev = 0.001;
  int faces = 0;
  for (const CcpIterate& it : r.iterates) {
    const Subproblem sp = build_ccp_subproblem(g, 0.012, rho_prev, eta_prev, full);
    if (it.rho == 1.0) {
      ++faces;
      double lo = 0.0, hi = 0.0;
      ASSERT_TRUE(rho_one_face(sp.problem, it.eta, lo, hi));
      ASSERT_TRUE(feasible_at_rho_one(sp, it.eta));
      // Independent: bisection on the direct cone evaluation from the chosen eta outwards.
      const double lo_b = bisect_face_end(sp, it.eta, -1.0), hi_b = bisect_face_end(sp, it.eta, 1.0);
      EXPECT_NEAR(lo, lo_b, 1e-12);
      EXPECT_NEAR(hi, hi_b, 1e-12);
      EXPECT_NEAR(it.eta, 0.5 * (lo_b + hi_b), 1e-12);
      EXPECT_GT(hi - lo, 1e-3);  // a real interval, not a point
    }
    rho_prev = it.rho;
    eta_prev = it.eta;
  }
  EXPECT_GE(faces, 1);
}
