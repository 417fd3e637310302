// The default scenario's physics: the paper's frequencies fall out of the physical parameters.
#include <gtest/gtest.h>

#include <cmath>

#include "twin/scan.h"
#include "twin/scenario.h"

using namespace scantwin;
using namespace scantwin::twin;

TEST(DefaultScenario, ValidatesAndHasThePaperRates) {
  const Scenario s = default_scenario();
  EXPECT_NO_THROW(s.validate());
  EXPECT_EQ(s.control_rate_hz, 10000.0);
  EXPECT_EQ(s.record_decimation(), 5);
  EXPECT_EQ(s.scan.regions, 4);
  EXPECT_EQ(s.scan.velocity_m_s, 0.1);
  // paper 4.2: omega_x = 41.1 rad/s (6.54 Hz) = 2 pi v / pitch
  EXPECT_NEAR(2 * M_PI * s.scan.velocity_m_s / s.disturbances.cogging.pitch_m, 41.1, 0.05);
  EXPECT_EQ(s.disturbances.gravity_canceller.mode_freq_hz, 7.5);
}

TEST(DefaultScenario, BeamModeIsStrongInRegionsTwoAndThree) {
  const Scenario s = default_scenario();
  const ScanTrajectory t = make_scan_trajectory(s.scan);
  double tr[5] = {0, 0, 0, 0, 0};
  for (const auto& seg : t.segments())
    if (seg.region > 0) tr[seg.region] = s.disturbances.gravity_canceller.transmission(seg.p0[1]);
  EXPECT_GT(tr[2], 3 * tr[1]);
  EXPECT_GT(tr[3], 3 * tr[4]);
  EXPECT_NEAR(tr[2], std::cos(M_PI * 0.15), 1e-12);  // y = -0.15 m on a 1 m beam
}

TEST(DefaultScenario, ControllerDefaultsComeFromThePlant) {
  const Scenario s = default_scenario();
  const ControllerParams c = default_controller_for(s.plant);
  for (int a = 0; a < 6; ++a) {
    EXPECT_EQ(s.controller.axis[a].bandwidth_hz, c.axis[a].bandwidth_hz);
    EXPECT_EQ(s.controller.axis[a].nominal_mass, c.axis[a].nominal_mass);
  }
}

TEST(Scenario, RejectsInconsistentRates) {
  Scenario s = default_scenario();
  s.record_rate_hz = 3000.0;  // 10 kHz / 3 kHz is not an integer
  EXPECT_THROW(s.validate(), std::invalid_argument);
  s = default_scenario();
  s.control_rate_hz = 5000.0;  // plant/controller still at 10 kHz
  EXPECT_THROW(s.validate(), std::invalid_argument);
}
