// The plane scan that seeds a second bisection (design.h, scan_filter_plane / optimize_alpha): the scan
// against an independent direct evaluation of eqs. 19-22 on the same points, and the frozen regression
// case where the bisection from the paper's start alone ends at a local optimum (0.89 of the global
// optimum found by tests/data/strong_cross_coupling/brute_force.py).
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <algorithm>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "designer/core/constraints.h"
#include "designer/core/design.h"
#include "test_support.h"

using namespace scantwin;
using namespace scantwin::designer;
using scantwin::testing_support::independent_check;
using scantwin::testing_support::public_case;

namespace {
constexpr double kSccOmega = 41.090645617992806;           // rad/s, the designer's and brute_force.py's peak
constexpr double kSccAlphaStar = 0.04379231838933912;      // brute_force.py (README of the data directory)

struct SccCase {
  PlantFrf plant;
  ControllerFrf controller;
  DisturbanceSpectrum disturbance;
};
const SccCase& scc() {
  static const SccCase c = [] {
    const std::string dir = std::string(SCANTWIN_TEST_DATA) + "/strong_cross_coupling/";
    SccCase s;
    s.plant = io::read_plant_csv(dir + "plant.csv");
    const io::GridCheck g{&s.plant.freq_hz, "plant.csv"};
    s.controller = io::read_controller_csv(dir + "controller.csv", g);
    s.disturbance = io::read_disturbance_csv(dir + "disturbance.csv", g);
    return s;
  }();
  return c;
}
}  // namespace

TEST(PlaneScan, BestPointAgreesWithAnIndependentEvaluationOfTheSameGrid) {
  const auto& pc = public_case();
  const Options o;  // paper defaults: g_m 4 dB, Phi_m 20 deg, beta 2, band [0.5, 2]
  const double omega = 41.04212220959925;
  const DesignGrid g = make_design_grid(pc.plant, pc.controller, pc.disturbance, 0, omega, o);
  const SeedScan s = scan_filter_plane(g, o, 0.0);
  ASSERT_TRUE(s.found);
  EXPECT_EQ(s.points, 400);
  // The same 400 points, by the test's own evaluation of eqs. 19-22 (test_support.h: own filter formula,
  // circle through the margin points, Perron root by power iteration, f_c by log-log interpolation).
  const scantwin::testing_support::IndependentEvaluator ev(pc.plant, pc.controller, pc.disturbance, 0, omega, o.margins.gm_db,
                                                           o.margins.pm_deg, o.beta, 0.5, 2.0);
  ASSERT_TRUE(std::isfinite(ev.f_c_hz()));
  double best = 0.0, best_loose = 0.0;
  for (int i = 1; i <= 20; ++i)
    for (int j = 0; j < 20; ++j) {
      const double rho = i / 20.0, eta = rho / (o.beta * (1.0 + kSeedMargin) * std::pow(1e4, j / 19.0));
      const auto chk = ev.check(rho, eta, 0.0);
      // Strictly inside by more than the scan's margin / on the closed set: brackets the scan's choice
      // (eq. 22 holds on this grid by construction: rho <= 1, rho / eta >= beta).
      if (chk.worst20 <= -1e-5 && chk.worst21 <= -1e-5) best = std::max(best, chk.alpha_bound);
      if (chk.worst20 <= 0.0 && chk.worst21 <= 0.0) best_loose = std::max(best_loose, chk.alpha_bound);
    }
  EXPECT_GE(s.alpha_limit, best * (1.0 - 1e-12));
  EXPECT_LE(s.alpha_limit, best_loose * (1.0 + 1e-12));
  EXPECT_NEAR(s.alpha_limit, alpha_limit(g, s.rho, s.eta), 1e-12 * s.alpha_limit);
  // The seed is feasible at what it supports (the second bisection's lower end).
  const auto at = independent_check(pc.plant, pc.controller, pc.disturbance, 0, omega, s.rho, s.eta,
                                    s.alpha_limit / (1.0 + 1e-6), o.margins.gm_db, o.margins.pm_deg, o.beta, 0.5, 2.0);
  EXPECT_TRUE(at.holds(0.0)) << at.worst19 << " " << at.worst20 << " " << at.worst21 << " " << at.worst22;
  // A floor above every point's bound: nothing found, and every point abandoned.
  const SeedScan none = scan_filter_plane(g, o, 10.0 * s.alpha_limit);
  EXPECT_FALSE(none.found);
  EXPECT_EQ(none.feasible_points, 0);
}

TEST(PlaneScan, StrongCrossCouplingReachesTheGlobalOptimumAFrozenLocalStop) {
  const SccCase& c = scc();
  Options o;
  const DesignGrid g = make_design_grid(c.plant, c.controller, c.disturbance, 0, kSccOmega, o);
  // The paper's single bisection: its CCP path ends at a local optimum (the regression being guarded).
  Options single = o;
  single.global_seed = false;
  DesignResult local;
  optimize_alpha(g, single, local);
  ASSERT_TRUE(local.feasible());
  EXPECT_LT(local.alpha.value, 0.92 * kSccAlphaStar);
  EXPECT_FALSE(local.second_start.plane.scanned);
  // With the plane scan's second start.
  DesignResult r;
  optimize_alpha(g, o, r);
  ASSERT_TRUE(r.feasible());
  EXPECT_TRUE(r.second_start.bisection_used());
  EXPECT_EQ(r.second_start.alpha_from_start, local.alpha.value);
  EXPECT_GE(r.alpha.value, 0.97 * kSccAlphaStar);
  EXPECT_LE(r.alpha.value, kSccAlphaStar * (1.0 + 1e-6));  // never above the global optimum
  const auto chk = independent_check(c.plant, c.controller, c.disturbance, 0, kSccOmega, r.filter.rho, r.filter.eta, r.alpha.value,
                                     o.margins.gm_db, o.margins.pm_deg, o.beta, 0.5, 2.0);
  EXPECT_TRUE(chk.holds(1e-9)) << chk.worst19 << " " << chk.worst20 << " " << chk.worst21 << " " << chk.worst22;
  // The subproblem hook (--export-cbf) numbers both runs' steps as result.steps does: no index twice.
  std::set<std::pair<int, int>> seen;
  int calls = 0, max_step = -1;
  DesignHooks hooks;
  hooks.on_subproblem = [&](const Subproblem&, int step, int it) {
    seen.insert({step, it});
    ++calls;
    max_step = std::max(max_step, step);
  };
  DesignResult hooked;
  optimize_alpha(g, o, hooked, hooks);
  EXPECT_EQ(hooked.alpha.value, r.alpha.value);
  EXPECT_EQ(static_cast<int>(seen.size()), calls);
  EXPECT_EQ(max_step + 1, static_cast<int>(hooked.iterations.steps.size()));
  bool seed_steps = false;
  for (const auto& st : r.iterations.steps) seed_steps |= st.phase.rfind("seed ", 0) == 0;
  EXPECT_TRUE(seed_steps);
  EXPECT_FALSE(r.warnings.empty());
}

// An infeasible start with a loop that is fine without filter: the paper's bisection finds nothing from
// it (and says why); the scan's start gives the design, and the result says both.
TEST(PlaneScan, InfeasibleStartPointStillGivesTheDesignAndSaysSo) {
  const SccCase& c = scc();
  Options o;
  o.rho_ini = 0.5;  // violates eq. 21 near 18 Hz on this plant
  o.eta_ini = 0.1;
  const DesignGrid g = make_design_grid(c.plant, c.controller, c.disturbance, 0, kSccOmega, o);
  DesignResult r;
  optimize_alpha(g, o, r);
  EXPECT_FALSE(r.initial_point.feasible);
  ASSERT_TRUE(r.feasible());
  EXPECT_TRUE(r.second_start.bisection_used());
  EXPECT_EQ(r.second_start.alpha_from_start, 0.0);
  EXPECT_GE(r.alpha.value, 0.97 * kSccAlphaStar);
  ASSERT_GE(r.warnings.size(), 2u);
  EXPECT_NE(r.warnings[0].find("NOT feasible"), std::string::npos) << r.warnings[0];
  EXPECT_NE(r.warnings[1].find("found no filter"), std::string::npos) << r.warnings[1];
  // A user's lower bracket end above what any filter supports stays infeasible (no seed beats it).
  Options high = o;
  high.alpha_min = 10.0 * kSccAlphaStar;
  DesignResult h;
  optimize_alpha(g, high, h);
  EXPECT_FALSE(h.feasible());
  EXPECT_FALSE(h.second_start.plane.found);
}

namespace {
// The frozen case with the interaction index raised to 0.9999 of what the loop without filter tolerates
// at every point of the Gershgorin band: that loop meets eq. 21 with little margin and every filter of
// useful width breaks it (a case of a randomized comparison with brute_force.py).
DesignGrid tight_band_grid(const Options& o) {
  const SccCase& c = scc();
  DesignGrid g = make_design_grid(c.plant, c.controller, c.disturbance, 0, kSccOmega, o);
  for (std::size_t k = 0; k < g.size(); ++k)
    if (g.lambda[k] > 0.0) g.lambda[k] = 0.9999 * std::abs(1.0 + g.L0[k]) / std::abs(g.L0[k]);
  return g;
}
// Eq. 1 at point k, written out here (not the designer's loop_with_filter).
std::complex<double> loop_by_eq1(const DesignGrid& g, std::size_t k, double rho, double eta) {
  const double w0 = g.omega_rad_s;
  const std::complex<double> s(0.0, g.w_rad_s[k]);
  return g.L0[k] * (s * s + 2.0 * rho * w0 * s + w0 * w0) / (s * s + 2.0 * eta * w0 * s + w0 * w0);
}
}  // namespace

// Only filters narrower than the plane scan's meet eq. 21 there; the narrow filters' scan finds one that
// supports more alpha than the loop without filter, and the second bisection starts from it.
TEST(PlaneScan, NarrowFilterBetterThanNoneIsFoundWhereWideOnesBreakEq21) {
  Options o;
  const DesignGrid g = tight_band_grid(o);
  for (std::size_t k = 0; k < g.size(); ++k)  // the loop without filter meets eq. 21 (and eq. 20: the case's)
    ASSERT_LE(g.lambda[k] * std::abs(g.L0[k]), std::abs(1.0 + g.L0[k])) << "point " << k;
  DesignResult r;
  optimize_alpha(g, o, r);
  EXPECT_FALSE(r.initial_point.feasible);
  EXPECT_EQ(r.second_start.alpha_from_start, 0.0);  // the bisection from the paper's start found nothing
  ASSERT_TRUE(r.second_start.plane.scanned);
  EXPECT_EQ(r.second_start.plane.feasible_points, 0);  // nor did the plane scan
  ASSERT_TRUE(r.feasible()) << r.reason;
  EXPECT_TRUE(r.second_start.narrow.scanned);
  EXPECT_TRUE(r.second_start.from_narrow());
  EXPECT_TRUE(r.second_start.bisection_used());
  EXPECT_LT(r.filter.rho, 0.05);
  EXPECT_GT(r.alpha.value, r.alpha.plain * o.alpha_stop_ratio);
  // eqs. 19-22 at the result, from eq. 1 directly.
  EXPECT_GE(r.filter.rho, g.beta * r.filter.eta);
  EXPECT_LE(r.filter.rho, 1.0);
  for (std::size_t k = 0; k < g.size(); ++k) {
    const std::complex<double> L = loop_by_eq1(g, k, r.filter.rho, r.filter.eta);
    EXPECT_LE(r.alpha.value * g.d[k], std::abs(1.0 + L) * (1.0 + 1e-9)) << "eq. 19 at point " << k;
    EXPECT_GE(std::abs(L + g.sigma), g.r_m * (1.0 - 1e-9)) << "eq. 20 at point " << k;
    EXPECT_LE(g.lambda[k] * std::abs(L), std::abs(1.0 + L) * (1.0 + 1e-9)) << "eq. 21 at point " << k;
  }
  bool warned = false;
  for (const std::string& w : r.warnings) warned = warned || w.find("narrow-filter scan") != std::string::npos;
  EXPECT_TRUE(warned);
}

// As above, but eq. 19 binds far below omega (|d| raised 1000x at ~2 Hz): no filter at omega narrow
// enough for eq. 21 changes the loop there, so none supports more than the loop without filter, and the
// infeasible verdict says that no filter found does better than none, with the plain loop's alpha.
TEST(PlaneScan, NoFilterBetterThanNoneIsSaidWithThePlainLoopsAlpha) {
  Options o;
  DesignGrid g = tight_band_grid(o);
  std::size_t k2 = 0;
  while (g.freq_hz[k2] < 2.0) ++k2;
  ASSERT_EQ(g.lambda[k2], 0.0);
  g.d[k2] *= 1000.0;
  DesignResult r;
  optimize_alpha(g, o, r);
  ASSERT_FALSE(r.feasible()) << r.brief_report();
  EXPECT_EQ(r.status, DesignStatus::Infeasible);
  ASSERT_TRUE(r.second_start.narrow.scanned);
  EXPECT_FALSE(r.second_start.from_narrow());
  EXPECT_NE(r.reason.find("no peak filter found does better than none"), std::string::npos) << r.reason;
  // The plain loop's alpha (eq. 19 with F = 1, here directly) and the narrow scan's best point, from eq. 1:
  // it meets eq. 21 and supports no more than the loop without filter (x the bisection's resolution).
  double plain = INFINITY;
  for (std::size_t k = 0; k < g.size(); ++k)
    if (g.d[k] > 0.0) plain = std::min(plain, std::abs(1.0 + g.L0[k]) / g.d[k]);
  EXPECT_NEAR(r.alpha.plain, plain, 1e-12 * plain);
  ASSERT_TRUE(r.second_start.narrow.found);
  double a = INFINITY;
  for (std::size_t k = 0; k < g.size(); ++k) {
    const std::complex<double> L = loop_by_eq1(g, k, r.second_start.narrow.rho, r.second_start.narrow.eta);
    EXPECT_LE(g.lambda[k] * std::abs(L), std::abs(1.0 + L)) << "eq. 21 at point " << k;
    if (g.d[k] > 0.0) a = std::min(a, std::abs(1.0 + L) / g.d[k]);
  }
  EXPECT_NEAR(a, r.second_start.narrow.alpha_limit, 1e-9 * a);
  EXPECT_LE(a, plain * o.alpha_stop_ratio);
}

// The claim is not made where a filter better than none exists but the user's bracket is too high.
TEST(PlaneScan, HighUserBracketDoesNotCallThePlainLoopTheBest) {
  const SccCase& c = scc();
  Options o;
  o.alpha_min = 10.0 * kSccAlphaStar;
  const DesignGrid g = make_design_grid(c.plant, c.controller, c.disturbance, 0, kSccOmega, o);
  DesignResult r;
  optimize_alpha(g, o, r);
  ASSERT_FALSE(r.feasible());
  EXPECT_FALSE(r.second_start.narrow.scanned);
  EXPECT_EQ(r.reason.find("better than none"), std::string::npos) << r.reason;
}

// Where the bisection from the scan's best point finds no filter (here: every SOCP stops at an
// iteration limit of 2, so both bisections fail at their lower ends), that point itself is the design:
// it was evaluated directly and supports more than the first result (none). Checked by the test's own
// evaluation of eqs. 19-22 (test_support.h), not the designer's.
TEST(PlaneScan, SeedPointIsTheDesignWhenTheBisectionFromItFindsNone) {
  const auto& pc = public_case();
  Options o;
  o.solver.max_iterations = 2;
  const double omega = 41.04212220959925;
  const DesignGrid g = make_design_grid(pc.plant, pc.controller, pc.disturbance, 0, omega, o);
  DesignResult r;
  optimize_alpha(g, o, r);
  EXPECT_EQ(r.second_start.alpha_from_start, 0.0);
  EXPECT_GT(r.iterations.solver_failures, 0);
  ASSERT_TRUE(r.second_start.plane.found);
  EXPECT_TRUE(r.second_start.ran());
  EXPECT_FALSE(r.second_start.bisection_used());
  ASSERT_TRUE(r.second_start.point_used());
  ASSERT_TRUE(r.feasible()) << r.reason;
  EXPECT_EQ(r.status, DesignStatus::Feasible);
  EXPECT_TRUE(r.reason.empty());
  EXPECT_EQ(r.filter.rho, r.second_start.plane.rho);
  EXPECT_EQ(r.filter.eta, r.second_start.plane.eta);
  // At the alpha it supports, less the relative 1e-12 the designer keeps against rounding.
  EXPECT_LT(r.alpha.value, r.second_start.plane.alpha_limit);
  EXPECT_GE(r.alpha.value, r.second_start.plane.alpha_limit * (1.0 - 2e-12));
  const auto at = independent_check(pc.plant, pc.controller, pc.disturbance, 0, omega, r.filter.rho, r.filter.eta, r.alpha.value,
                                    o.margins.gm_db, o.margins.pm_deg, o.beta, 0.5, 2.0);
  EXPECT_TRUE(at.holds(0.0)) << at.worst19 << " " << at.worst20 << " " << at.worst21 << " " << at.worst22;
  EXPECT_GT(at.worst19, -1e-9);  // eq. 19 binds: the point's whole alpha bound is claimed, no more
  bool warned = false;
  for (const std::string& w : r.warnings) warned = warned || w.find("the design is that point itself") != std::string::npos;
  EXPECT_TRUE(warned);
  // With a working solver the result does as well, to the bisection's resolution (the grid point is
  // taken over a bisection's filter only where it supports more by more than alpha_stop_ratio).
  DesignResult full;
  optimize_alpha(g, Options{}, full);
  ASSERT_TRUE(full.feasible());
  EXPECT_FALSE(full.second_start.point_used());
  EXPECT_GE(full.alpha.value * o.alpha_stop_ratio, r.alpha.value);
}

// Cases found at 0.98 of alpha* by a randomized comparison with brute_force.py: the first bisection
// stops within alpha_stop_ratio of an upper end where a CCP step failed, which proves nothing, and the
// plane scan's best point supports more than its result but less than result x alpha_stop_ratio. Such
// a point still seeds a second bisection.
// Frozen on the public grid with the automatic bracket (paper defaults): 0.99503 of alpha* from the
// paper's start, the scan's best point 0.99559, the second bisection at least that. No warning: the gain
// is below the bisection's resolution.
TEST(PlaneScan, ScanPointWithinTheBisectionsResolutionStillSeedsASecondBisection) {
  const auto& pc = public_case();
  const Options o;
  const double omega = 41.04212220959925;
  const DesignGrid g = make_design_grid(pc.plant, pc.controller, pc.disturbance, 0, omega, o);
  DesignResult r;
  optimize_alpha(g, o, r);
  ASSERT_TRUE(r.feasible());
  ASSERT_TRUE(r.second_start.plane.found);
  EXPECT_GT(r.second_start.plane.alpha_limit, r.second_start.alpha_from_start);
  EXPECT_LT(r.second_start.plane.alpha_limit, r.second_start.alpha_from_start * o.alpha_stop_ratio);  // the case being frozen
  EXPECT_TRUE(r.second_start.ran());
  // The second bisection starts at what the seed supports, less the margin its linearization needs.
  EXPECT_GE(r.alpha.value, r.second_start.plane.alpha_limit / (1.0 + 2.0 * o.constraint_margin + 1e-9));
  EXPECT_GT(r.alpha.value, r.second_start.alpha_from_start);
  const auto at = independent_check(pc.plant, pc.controller, pc.disturbance, 0, omega, r.filter.rho, r.filter.eta, r.alpha.value, o.margins.gm_db,
                                    o.margins.pm_deg, o.beta, 0.5, 2.0);
  EXPECT_TRUE(at.holds(0.0)) << at.worst19 << " " << at.worst20 << " " << at.worst21 << " " << at.worst22;
  EXPECT_NEAR(r.alpha.value, at.alpha_bound, 1e-9 * at.alpha_bound);  // alpha: what the filter supports
  for (const std::string& w : r.warnings) EXPECT_EQ(w.find("local optimum"), std::string::npos) << w;
}
