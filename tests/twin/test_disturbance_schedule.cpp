// twin/disturbance_schedule.h: lines that appear or disappear at a given scan (operation.line_schedule).
#include <gtest/gtest.h>

#include <cmath>

#include "twin/closed_loop.h"
#include "twin/disturbance_schedule.h"
#include "twin/scenario.h"

using namespace scantwin;
using namespace scantwin::twin;

TEST(DisturbanceSchedule, EachLineTakesTheAmplitudeOfItsLastStepUpToTheScan) {
  const DisturbanceParams base = Scenario::default_disturbances();
  const std::vector<LineStep> sched = {{4, "beam_mode", 1.0}, {6, "cogging", 0.0}, {8, "beam_mode", 0.0}};
  validate_line_schedule(sched, "s");
  for (int scan : {1, 2, 3}) {
    const DisturbanceParams d = disturbances_for_scan(base, sched, scan);
    EXPECT_EQ(d.gravity_canceller.mode_force_amplitude_N, base.gravity_canceller.mode_force_amplitude_N) << scan;
    EXPECT_EQ(d.cogging.amplitude_N, base.cogging.amplitude_N) << scan;
  }
  EXPECT_EQ(disturbances_for_scan(base, sched, 4).gravity_canceller.mode_force_amplitude_N, 1.0);
  EXPECT_EQ(disturbances_for_scan(base, sched, 5).cogging.amplitude_N, base.cogging.amplitude_N);
  EXPECT_EQ(disturbances_for_scan(base, sched, 6).cogging.amplitude_N, 0.0);
  EXPECT_EQ(disturbances_for_scan(base, sched, 7).gravity_canceller.mode_force_amplitude_N, 1.0);
  EXPECT_EQ(disturbances_for_scan(base, sched, 8).gravity_canceller.mode_force_amplitude_N, 0.0);
  EXPECT_EQ(disturbances_for_scan(base, sched, 100).cogging.amplitude_N, 0.0);
  // Everything else is the base's.
  const DisturbanceParams d = disturbances_for_scan(base, sched, 9);
  EXPECT_EQ(d.gravity_canceller.mode_freq_hz, base.gravity_canceller.mode_freq_hz);
  EXPECT_EQ(d.gravity_canceller.band_force_rms_N, base.gravity_canceller.band_force_rms_N);
  EXPECT_EQ(d.cogging.pitch_m, base.cogging.pitch_m);
}

TEST(DisturbanceSchedule, BadStepsAreRejectedNamingTheField) {
  auto msg = [](std::vector<LineStep> s) {
    try {
      validate_line_schedule(s, "op.line_schedule");
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("(accepted)");
  };
  EXPECT_EQ(msg({{1, "cogging", 0.0}}).rfind("op.line_schedule[0].from_scan: must be >= 2", 0), 0u);
  EXPECT_EQ(msg({{5, "cogging", 0.0}, {4, "beam_mode", 1.0}}).rfind("op.line_schedule[1].from_scan:", 0), 0u);
  EXPECT_EQ(msg({{3, "ground", 1.0}}), "op.line_schedule[0].line: must be cogging or beam_mode (got 'ground')");
  EXPECT_EQ(msg({{3, "", 1.0}}), "op.line_schedule[0].line: must be cogging or beam_mode (got '')");
  EXPECT_EQ(msg({{3, "cogging", -1.0}}), "op.line_schedule[0].amplitude_N: must be finite and >= 0 N");
  EXPECT_EQ(msg({{3, "cogging", NAN}}), "op.line_schedule[0].amplitude_N: must be finite and >= 0 N");
  EXPECT_EQ(msg({{3, "cogging", 0.0}, {3, "beam_mode", 1.0}}), "(accepted)");  // two lines at one scan
}

// The scheduled amplitude is what the closed loop sees: the x error's 15 Hz content (a beam mode moved
// there) is absent with 0 N and present with 1 N, measured by correlating the error with that sine.
TEST(DisturbanceSchedule, AScheduledLineIsInTheSimulatedError) {
  Scenario s = default_scenario();
  s.scan.regions = 1;
  s.scan.region_duration_s = 4.0;
  s.disturbances.gravity_canceller.mode_freq_hz = 15.0;
  s.disturbances.gravity_canceller.mode_linewidth_hz = 0.0;
  s.disturbances.gravity_canceller.mode_force_amplitude_N = 0.0;
  s.operation.line_schedule = {{2, "beam_mode", 1.0}};
  auto amplitude_at = [&](int scan) {
    Scenario sc = s;
    sc.disturbances = disturbances_for_scan(s.disturbances, s.operation.line_schedule, scan);
    ScanSimOptions o;
    o.record_control = false;
    const auto res = simulate_scan(sc, o);
    const auto& r = res.errors.regions.at(0);
    double c = 0.0, q = 0.0;
    const std::size_t n = r.t_s.size();
    for (std::size_t k = 0; k < n; ++k) {
      c += r.error(0, static_cast<Eigen::Index>(k)) * std::cos(2 * M_PI * 15.0 * r.t_s[k]);
      q += r.error(0, static_cast<Eigen::Index>(k)) * std::sin(2 * M_PI * 15.0 * r.t_s[k]);
    }
    return 2.0 * std::hypot(c, q) / static_cast<double>(n);
  };
  const double off = amplitude_at(1), on = amplitude_at(2);
  EXPECT_GT(on, 10.0 * off) << "15 Hz amplitude, count: scan 1 " << off << ", scan 2 " << on;
}
