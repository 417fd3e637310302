// Scan trajectory of the stage (paper section 2.1, Fig. 3): four scan regions at constant velocity
// along x, joined by jerk-limited acceleration / deceleration phases, in a meander (forward,
// backward, ...) with a jerk-limited step along y between the regions.
//
// Units: m, m/s, m/s^2, m/s^3, s. The reference of the other axes (tz, z, tx, ty) is zero.
// Every instant carries a region label: 1..R inside the constant-velocity scan regions, 0 in the
// transitions (lead-in, acceleration, settling, deceleration, y step, lead-out).
#pragma once

#include <cstddef>
#include <vector>

namespace scantwin::twin {

struct ScanParams {
  int regions = 4;                    // R, scan regions (paper: 4)
  double velocity_m_s = 0.1;          // scan velocity along x in the regions (paper: 0.1 m/s)
  double region_duration_s = 12.0;    // constant-velocity time per region (resolves 1/12 Hz)
  double max_acceleration_m_s2 = 1.0; // |a| bound of the transitions (x and y)
  double max_jerk_m_s3 = 10.0;        // |j| bound of the transitions (x and y)
  double settle_s = 0.5;              // constant velocity after each acceleration, before a region (label 0)
  double lead_in_s = 0.2;             // at rest before the first acceleration
  double lead_out_s = 0.2;            // at rest after the last deceleration
  bool meander = true;                // true: x direction alternates; false: x returns to the start
  double y_start_m = -0.45;           // y position of region 1
  double y_step_m = 0.3;              // y offset between consecutive regions (0: no y motion)
  double y_max_velocity_m_s = 0.2;    // cruise velocity bound of the y step
  void validate() const;              // throws std::invalid_argument naming the field
};

// Reference at one instant, for the two moving axes (index 0 = x, 1 = y).
struct TrajectoryPoint {
  double position_m[2] = {0.0, 0.0};
  double velocity_m_s[2] = {0.0, 0.0};
  double acceleration_m_s2[2] = {0.0, 0.0};
  double jerk_m_s3[2] = {0.0, 0.0};
  int region = 0;
};

// Piecewise constant-jerk trajectory (cubic position). Build with make_scan_trajectory().
class ScanTrajectory {
 public:
  struct Segment {
    double t0_s = 0.0, duration_s = 0.0;
    double p0[2] = {0, 0}, v0[2] = {0, 0}, a0[2] = {0, 0}, jerk[2] = {0, 0};
    int region = 0;
  };

  double duration_s() const { return duration_s_; }
  int regions() const { return regions_; }
  const std::vector<Segment>& segments() const { return segments_; }
  // Reference at time t (clamped to [0, duration]). O(log n) segment search.
  TrajectoryPoint at(double t_s) const;
  // Same, with a caller-held cursor for monotonically increasing t (O(1) amortized, no allocation).
  TrajectoryPoint at(double t_s, std::size_t& cursor) const;

  // Builder interface (used by make_scan_trajectory): append a constant-jerk segment.
  void append(double duration_s, double jerk_x, double jerk_y, int region);
  void set_start(double x_m, double y_m);
  void set_regions(int r) { regions_ = r; }
  // The next appended segment starts at exactly velocity v on `axis` (removes the floating-point
  // residue of a completed S-curve; the residue must be < 1e-9 m/s, else std::logic_error).
  void snap_velocity(int axis, double v);
  // End state of the trajectory so far.
  Segment end_state() const;

 private:
  TrajectoryPoint eval(const Segment& s, double t_s) const;
  std::vector<Segment> segments_;
  double start_[2] = {0.0, 0.0};
  double duration_s_ = 0.0;
  int regions_ = 0;
  bool snap_[2] = {false, false};
  double snap_v_[2] = {0.0, 0.0};
};

ScanTrajectory make_scan_trajectory(const ScanParams& params);

// Durations of a jerk-limited (S-curve) velocity change |dv| with bounds a_max, j_max:
// jerk phase t_j, constant-acceleration phase t_a, jerk phase t_j (total 2 t_j + t_a).
struct SCurve {
  double t_jerk_s = 0.0;
  double t_const_s = 0.0;
  double peak_acceleration_m_s2 = 0.0;
  double total_s() const { return 2.0 * t_jerk_s + t_const_s; }
};
SCurve s_curve_for_velocity_change(double dv_m_s, double a_max_m_s2, double j_max_m_s3);

}  // namespace scantwin::twin
