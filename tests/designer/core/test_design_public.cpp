// Acceptance on the public paper-like case (oracle README), and the bisection's invariants.
#include <gtest/gtest.h>

#include <fstream>

#include "designer/core/design.h"
#include "designer/io/result_json.h"
#include "designer/io/design_yaml.h"
#include "test_support.h"

using namespace scantwin;
using namespace scantwin::designer;
namespace ts = scantwin::testing_support;

namespace {

DesignInput public_input(bool with_disturbance_file) {
  const auto& c = ts::public_case();
  DesignInput in;
  in.plant = c.plant;
  in.controller = c.controller;
  in.errors = c.errors;
  if (with_disturbance_file) in.disturbance = c.disturbance;
  in.axis = 0;
  return in;
}

Options public_options() { return load_design_yaml(ts::kCaseDir + "design.yaml"); }

void expect_acceptance(const DesignResult& r, const Options& o) {
  ASSERT_TRUE(r.feasible()) << r.reason;
  EXPECT_EQ(r.status, DesignStatus::Feasible);
  EXPECT_NEAR(r.filter.omega_rad_s, ts::kOmegaExpected, 1e-4 * ts::kOmegaExpected);
  EXPECT_GE(r.alpha.value, 0.97 * ts::kAlphaStar);
  EXPECT_LE(r.alpha.value, ts::kAlphaStar * (1.0 + 1e-6));  // alpha* is the global optimum on this grid
  // Every constraint, evaluated directly and independently of the solver and of the designer's checker.
  const auto& c = ts::public_case();
  const auto chk = ts::independent_check(c.plant, c.controller, c.disturbance, 0, r.filter.omega_rad_s, r.filter.rho, r.filter.eta, r.alpha.value,
                                         o.margins.gm_db, o.margins.pm_deg, o.beta, o.gershgorin_band[0], o.gershgorin_band[1]);
  EXPECT_TRUE(chk.holds(1e-9)) << chk.worst19 << " " << chk.worst20 << " " << chk.worst21 << " " << chk.worst22;
  ASSERT_TRUE(r.rms_without && r.rms_with);
  EXPECT_NEAR((*r.rms_without)(0), ts::kRmsWithout, 0.05 * ts::kRmsWithout);
  EXPECT_NEAR((*r.rms_with)(0), ts::kRmsWithAlphaStar, 0.05 * ts::kRmsWithAlphaStar);
  // Active constraints of the oracle: eq. 19 near 7.6 Hz and eq. 20 near 34 Hz.
  bool ws = false, circle = false;
  for (const auto& a : r.constraints.active) {
    ws |= a.family == "ws_19" && std::abs(a.f_hz - 7.6) < 0.5;
    circle |= a.family == "circle_20" && std::abs(a.f_hz - 34.0) < 2.0;
  }
  EXPECT_TRUE(ws && circle) << r.full_report();
}

// Per bisection run (the first, and the seed run's steps prefixed "seed "): accepted alphas increase,
// rejected ones decrease, every accepted below every rejected; the result's run ends with its accepted
// and rejected alphas within stop_ratio. The reported alpha is what the filter supports: eq. 19's bound
// at (rho, eta), by the test's own evaluation, and at least the accepted alpha.
void expect_monotone_bisection(const DesignResult& r, double stop_ratio, const Options& o) {
  double max_ok[2] = {0.0, 0.0}, min_ng[2] = {INFINITY, INFINITY}, last_ok[2] = {0.0, 0.0};
  for (const auto& s : r.iterations.steps) {
    const int run = s.phase.rfind("seed ", 0) == 0 ? 1 : 0;
    if (s.outcome == CcpOutcome::Feasible) {
      EXPECT_GT(s.alpha, last_ok[run]) << "accepted alphas must increase";
      last_ok[run] = s.alpha;
      max_ok[run] = std::max(max_ok[run], s.alpha);
    } else {
      EXPECT_LT(s.alpha, min_ng[run]) << "rejected alphas must decrease";
      min_ng[run] = std::min(min_ng[run], s.alpha);
    }
    EXPECT_LT(max_ok[run], min_ng[run]);
  }
  if (r.second_start.point_used()) {  // the filter is the plane scan's point itself: no bisection accepted it
    EXPECT_EQ(r.alpha.bisection, 0.0);
  } else {
    const int run = r.second_start.bisection_used() ? 1 : 0;
    EXPECT_EQ(r.alpha.bisection, max_ok[run]);
    EXPECT_EQ(r.alpha.ng, min_ng[run]);
    EXPECT_LE(r.alpha.ng / r.alpha.bisection, stop_ratio);
    EXPECT_GT(r.alpha.ng / r.alpha.bisection, 1.0);
    EXPECT_GE(r.alpha.value, r.alpha.bisection);
  }
  const auto& c = ts::public_case();
  const auto chk = ts::independent_check(c.plant, c.controller, c.disturbance, r.axis, r.filter.omega_rad_s, r.filter.rho, r.filter.eta, r.alpha.value,
                                         o.margins.gm_db, o.margins.pm_deg, o.beta, o.gershgorin_band[0], o.gershgorin_band[1]);
  EXPECT_NEAR(r.alpha.value, chk.alpha_bound, 1e-9 * chk.alpha_bound);
}

}  // namespace

TEST(DesignPublic, WithItsDesignYamlEstimatingTheDisturbance) {
  const Options o = public_options();
  const DesignResult r = design_peak_filter(public_input(false), o);
  expect_acceptance(r, o);
  expect_monotone_bisection(r, o.alpha_stop_ratio, o);
  EXPECT_TRUE(r.initial_point.feasible);
  EXPECT_NEAR(r.alpha.plain, 0.010749573025482857, 1e-9);
  EXPECT_EQ(r.iterations.solver_failures, 0);
  std::ofstream(std::string(SCANTWIN_BINARY_DIR) + "/design_public_report.txt") << r.full_report();
}

TEST(DesignPublic, WithItsDisturbanceFile) {
  const Options o = public_options();
  const DesignResult r = design_peak_filter(public_input(true), o);
  expect_acceptance(r, o);
  expect_monotone_bisection(r, o.alpha_stop_ratio, o);
}

TEST(DesignPublic, AutomaticBracket) {
  Options o = public_options();
  o.alpha_min.reset();
  o.alpha_max.reset();
  const DesignResult r = design_peak_filter(public_input(true), o);
  expect_acceptance(r, o);
  // The first bisection's lower end: the closed-form bound of the initial filter (r.alpha.lo is the
  // second run's where the seed's bisection gave the result).
  ASSERT_FALSE(r.iterations.steps.empty());
  EXPECT_EQ(r.iterations.steps.front().phase, "lower");
  EXPECT_NEAR(r.iterations.steps.front().alpha, r.alpha.initial, 1e-6 * r.alpha.initial);
  if (!r.second_start.bisection_used()) {
    EXPECT_NEAR(r.alpha.lo, r.alpha.initial, 1e-6 * r.alpha.initial);
  }
  bool doubled = false;
  for (const auto& s : r.iterations.steps) doubled |= s.phase == "upper";
  EXPECT_TRUE(doubled);
}

TEST(DesignPublic, GivenOmegaIsUsed) {
  DesignInput in = public_input(true);
  in.omega_rad_s = 41.1;  // the paper's value
  const DesignResult r = design_peak_filter(in, public_options());
  ASSERT_TRUE(r.feasible());
  EXPECT_EQ(r.filter.omega_rad_s, 41.1);
  EXPECT_TRUE(r.peak.given);
}

TEST(DesignInfeasible, AbsurdMarginsAreAResultNotAnException) {
  Options o = public_options();
  o.margins.gm_db = 20.0;  // |L + sigma| >= r_m with a huge circle: the loop without filter violates it
  o.margins.pm_deg = 80.0;
  const DesignResult r = design_peak_filter(public_input(true), o);
  EXPECT_FALSE(r.feasible());
  EXPECT_EQ(r.status, DesignStatus::Infeasible);
  EXPECT_NE(r.reason.find("eq. 20"), std::string::npos) << r.reason;
  EXPECT_NE(r.reason.find("without filter"), std::string::npos) << r.reason;
  EXPECT_FALSE(r.initial_point.feasible);
  EXPECT_EQ(r.reason.find('\n'), std::string::npos);
  EXPECT_FALSE(r.rms_with.has_value());
  const auto j = result_to_json(r);
  EXPECT_FALSE(j.at("feasible").get<bool>());
}

TEST(DesignInfeasible, UnreachableAlphaBracket) {
  Options o = public_options();
  o.alpha_min = 5.0;  // far above alpha*: eq. 19 cannot hold at the lower end
  o.alpha_max = 50.0;
  const DesignResult r = design_peak_filter(public_input(true), o);
  EXPECT_FALSE(r.feasible());
  EXPECT_EQ(r.status, DesignStatus::Infeasible);
  EXPECT_NE(r.reason.find("eq. 19"), std::string::npos) << r.reason;
}

TEST(DesignResultJson, HasTheDataFormatKeys) {
  const DesignResult r = design_peak_filter(public_input(true), public_options());
  const auto j = result_to_json(r);
  for (const char* k : {"axis", "omega_rad_s", "rho", "eta", "alpha", "feasible", "predicted_rms", "iterations",
                        "active_constraints", "margins", "timings_s"})
    EXPECT_TRUE(j.contains(k)) << k;
  EXPECT_EQ(j.at("axis"), "x");
  EXPECT_EQ(j.at("predicted_rms").at("x").at("without").get<double>(), (*r.rms_without)(0));
  const auto f = io::filter_result_from_json(j, "mem.json");
  EXPECT_EQ(f.filter.rho, r.filter.rho);
}

TEST(DesignPublic, EveryAxisDesignIsVerifiedIndependently) {
  // Not tuned to x: each axis has its own loop, disturbance, peak and binding constraints.
  Options o;  // paper defaults, automatic bracket
  const auto& c = ts::public_case();
  for (int axis = 1; axis < kNumAxes; ++axis) {
    DesignInput in = public_input(true);
    in.axis = axis;
    const DesignResult r = design_peak_filter(in, o);
    ASSERT_TRUE(r.feasible()) << axis_name(axis) << ": " << r.reason;
    const auto chk = ts::independent_check(c.plant, c.controller, c.disturbance, axis, r.filter.omega_rad_s, r.filter.rho, r.filter.eta,
                                           r.alpha.value, o.margins.gm_db, o.margins.pm_deg, o.beta, 0.5, 2.0);
    EXPECT_TRUE(chk.holds(1e-9)) << axis_name(axis) << " " << chk.worst19 << " " << chk.worst20 << " " << chk.worst21;
    EXPECT_GE(r.alpha.value, r.alpha.initial * (1.0 - 1e-6)) << "never worse than the initial filter";
    expect_monotone_bisection(r, o.alpha_stop_ratio, o);
  }
}

// The public case's FRF thinned to every 4th point, the 6.53 Hz line's point and its neighbours dropped:
// the parabola through the remaining points still finds the line, so the between-points check agrees
// with the chosen peak and gives no warning (the warning itself: test_spectra.cpp, PeakBetweenPoints).
TEST(DesignPublic, CoarseFrfGridWhoseParabolaFindsTheLineGivesNoWarning) {
  const auto& c = ts::public_case();
  DesignInput thin = public_input(false);
  thin.plant.freq_hz.clear();
  thin.plant.P.clear();
  thin.plant.coherence.clear();
  thin.controller.freq_hz.clear();
  thin.controller.C.clear();
  std::size_t k0 = 0;  // the FRF point of the 6.53 Hz line
  for (std::size_t k = 0; k < c.plant.size(); ++k)
    if (std::abs(c.plant.freq_hz[k] - 6.532) < std::abs(c.plant.freq_hz[k0] - 6.532)) k0 = k;
  for (std::size_t k = (k0 + 2) % 4; k < c.plant.size(); k += 4) {
    thin.plant.freq_hz.push_back(c.plant.freq_hz[k]);
    thin.plant.P.push_back(c.plant.P[k]);
    if (!c.plant.coherence.empty()) thin.plant.coherence.push_back(c.plant.coherence[k]);
    thin.controller.freq_hz.push_back(c.controller.freq_hz[k]);
    thin.controller.C.push_back(c.controller.C[k]);
  }
  DesignHooks no_prediction;
  no_prediction.predict_rms = false;
  auto coarse_warning = [](const DesignResult& d) {
    for (const auto& w : d.warnings)
      if (w.find("FRF grid is too coarse") != std::string::npos) return true;
    return false;
  };
  const DesignResult r = design_peak_filter(thin, public_options(), no_prediction);
  ASSERT_TRUE(r.feasible()) << r.reason;
  EXPECT_NEAR(r.peak.f_hz, 6.532, 0.01);
  EXPECT_NEAR(r.peak.between_points.f_hz, 6.532, 0.02);
  EXPECT_FALSE(coarse_warning(r));
  const DesignResult full = design_peak_filter(public_input(false), public_options(), no_prediction);
  EXPECT_FALSE(coarse_warning(full));
  EXPECT_NEAR(full.peak.between_points.f_hz, full.peak.f_hz, 0.01);
}
