// Jerk-limited meander scan trajectory (twin/scan.h): continuity, bounds, constant-velocity regions.
#include <gtest/gtest.h>

#include <cmath>

#include "twin/scan.h"

using namespace scantwin::twin;

namespace {
ScanParams short_scan() {
  ScanParams p;
  p.region_duration_s = 2.0;
  return p;
}
}  // namespace

TEST(ScanTrajectory, PositionVelocityAccelerationAreContinuous) {
  const ScanParams p = short_scan();
  const ScanTrajectory t = make_scan_trajectory(p);
  const auto& seg = t.segments();
  ASSERT_GT(seg.size(), 10u);
  for (std::size_t i = 1; i < seg.size(); ++i) {
    // end of segment i-1 by its own cubic vs. start of segment i
    const auto& a = seg[i - 1];
    const double d = a.duration_s;
    for (int ax = 0; ax < 2; ++ax) {
      const double pe = a.p0[ax] + a.v0[ax] * d + 0.5 * a.a0[ax] * d * d + a.jerk[ax] * d * d * d / 6.0;
      const double ve = a.v0[ax] + a.a0[ax] * d + 0.5 * a.jerk[ax] * d * d;
      const double ae = a.a0[ax] + a.jerk[ax] * d;
      EXPECT_NEAR(seg[i].p0[ax], pe, 1e-12) << "segment " << i;
      EXPECT_NEAR(seg[i].v0[ax], ve, 1e-12) << "segment " << i;
      EXPECT_NEAR(seg[i].a0[ax], ae, 1e-11) << "segment " << i;
    }
    EXPECT_NEAR(seg[i].t0_s, a.t0_s + d, 1e-12);
  }
  // Finite differences of the sampled position agree with the analytic velocity.
  const double h = 1e-5;
  for (double tt = 0.01; tt < t.duration_s() - 0.01; tt += 0.0137) {
    const double v_fd = (t.at(tt + h).position_m[0] - t.at(tt - h).position_m[0]) / (2 * h);
    EXPECT_NEAR(v_fd, t.at(tt).velocity_m_s[0], 1e-6);
  }
}

TEST(ScanTrajectory, JerkAndAccelerationBoundsHold) {
  const ScanParams p = short_scan();
  const ScanTrajectory t = make_scan_trajectory(p);
  for (const auto& s : t.segments()) {
    for (int ax = 0; ax < 2; ++ax) {
      EXPECT_LE(std::abs(s.jerk[ax]), p.max_jerk_m_s3 * (1 + 1e-12));
      EXPECT_LE(std::abs(s.a0[ax]), p.max_acceleration_m_s2 * (1 + 1e-9));
      EXPECT_LE(std::abs(s.a0[ax] + s.jerk[ax] * s.duration_s), p.max_acceleration_m_s2 * (1 + 1e-9));
    }
  }
}

TEST(ScanTrajectory, RegionsAreAtConstantVelocityAndAlternate) {
  const ScanParams p = short_scan();
  const ScanTrajectory t = make_scan_trajectory(p);
  std::vector<double> region_time(p.regions + 1, 0.0);
  int last_region = 0;
  for (const auto& s : t.segments()) {
    region_time[s.region] += s.duration_s;
    if (s.region == 0) continue;
    EXPECT_GE(s.region, last_region);
    last_region = s.region;
    const double expected_v = (s.region % 2 == 1 ? 1.0 : -1.0) * p.velocity_m_s;  // meander
    EXPECT_NEAR(s.v0[0], expected_v, 1e-12);
    EXPECT_EQ(s.a0[0], 0.0);
    EXPECT_EQ(s.jerk[0], 0.0);
    EXPECT_EQ(s.v0[1], 0.0);
    EXPECT_EQ(s.a0[1], 0.0);
    // y of region r is y_start + (r - 1) y_step
    EXPECT_NEAR(s.p0[1], p.y_start_m + (s.region - 1) * p.y_step_m, 1e-9);
  }
  for (int r = 1; r <= p.regions; ++r) EXPECT_NEAR(region_time[r], p.region_duration_s, 1e-12);
  // ends at rest
  const TrajectoryPoint e = t.at(t.duration_s());
  EXPECT_NEAR(e.velocity_m_s[0], 0.0, 1e-12);
  EXPECT_NEAR(e.velocity_m_s[1], 0.0, 1e-12);
  EXPECT_EQ(t.at(t.duration_s()).region, 0);
}

TEST(ScanTrajectory, SCurveMatchesClosedForm) {
  // Trapezoidal acceleration: dv = a_max (t_a + t_j); triangular: dv = j t_j^2.
  SCurve c = s_curve_for_velocity_change(0.1, 1.0, 10.0);
  EXPECT_NEAR(c.peak_acceleration_m_s2 * (c.t_const_s + c.t_jerk_s), 0.1, 1e-15);
  EXPECT_NEAR(c.t_jerk_s, 0.1, 1e-15);
  c = s_curve_for_velocity_change(0.01, 1.0, 10.0);  // a_max^2 / j = 0.1 > 0.01: triangular
  EXPECT_EQ(c.t_const_s, 0.0);
  EXPECT_NEAR(10.0 * c.t_jerk_s * c.t_jerk_s, 0.01, 1e-15);
}

TEST(ScanTrajectory, CursorLookupEqualsBinarySearch) {
  const ScanTrajectory t = make_scan_trajectory(short_scan());
  std::size_t cur = 0;
  for (double tt = 0.0; tt < t.duration_s(); tt += 1e-3) {
    const TrajectoryPoint a = t.at(tt), b = t.at(tt, cur);
    EXPECT_EQ(a.position_m[0], b.position_m[0]);
    EXPECT_EQ(a.region, b.region);
  }
}

TEST(ScanParams, RejectsUnphysicalValues) {
  ScanParams p;
  p.velocity_m_s = -0.1;
  EXPECT_THROW(p.validate(), std::invalid_argument);
  p = ScanParams{};
  p.max_jerk_m_s3 = 0.0;
  EXPECT_THROW(p.validate(), std::invalid_argument);
}
