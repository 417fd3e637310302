#include "twin/scan.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace scantwin::twin {

namespace {
void require(bool ok, const char* field, const char* what) {
  if (!ok) throw std::invalid_argument(std::string("scan.") + field + ": " + what);
}
}  // namespace

void ScanParams::validate() const {
  require(regions >= 1 && regions <= 64, "regions", "must be in 1..64");
  require(std::isfinite(velocity_m_s) && velocity_m_s > 0.0 && velocity_m_s <= 5.0, "velocity_m_s",
          "must be in (0, 5] m/s");
  require(std::isfinite(region_duration_s) && region_duration_s > 0.0 && region_duration_s <= 3600.0,
          "region_duration_s", "must be in (0, 3600] s");
  require(std::isfinite(max_acceleration_m_s2) && max_acceleration_m_s2 > 0.0 &&
              max_acceleration_m_s2 <= 100.0,
          "max_acceleration_m_s2", "must be in (0, 100] m/s^2");
  require(std::isfinite(max_jerk_m_s3) && max_jerk_m_s3 > 0.0 && max_jerk_m_s3 <= 1e5, "max_jerk_m_s3",
          "must be in (0, 1e5] m/s^3");
  require(std::isfinite(settle_s) && settle_s >= 0.0 && settle_s <= 60.0, "settle_s", "must be in [0, 60] s");
  require(std::isfinite(lead_in_s) && lead_in_s >= 0.0 && lead_in_s <= 60.0, "lead_in_s",
          "must be in [0, 60] s");
  require(std::isfinite(lead_out_s) && lead_out_s >= 0.0 && lead_out_s <= 60.0, "lead_out_s",
          "must be in [0, 60] s");
  require(std::isfinite(y_start_m) && std::abs(y_start_m) <= 10.0, "y_start_m", "must be in [-10, 10] m");
  require(std::isfinite(y_step_m) && std::abs(y_step_m) <= 10.0, "y_step_m", "must be in [-10, 10] m");
  require(std::isfinite(y_max_velocity_m_s) && y_max_velocity_m_s > 0.0 && y_max_velocity_m_s <= 5.0,
          "y_max_velocity_m_s", "must be in (0, 5] m/s");
}

SCurve s_curve_for_velocity_change(double dv, double a_max, double j_max) {
  if (!(a_max > 0.0) || !(j_max > 0.0)) throw std::invalid_argument("s_curve: a_max and j_max must be > 0");
  SCurve c;
  dv = std::abs(dv);
  if (dv == 0.0) return c;
  if (dv >= a_max * a_max / j_max) {  // reaches a_max: jerk, constant a_max, jerk
    c.t_jerk_s = a_max / j_max;
    c.t_const_s = dv / a_max - c.t_jerk_s;
    c.peak_acceleration_m_s2 = a_max;
  } else {  // triangular acceleration profile
    c.t_jerk_s = std::sqrt(dv / j_max);
    c.t_const_s = 0.0;
    c.peak_acceleration_m_s2 = j_max * c.t_jerk_s;
  }
  return c;
}

void ScanTrajectory::set_start(double x, double y) {
  if (!segments_.empty()) throw std::logic_error("ScanTrajectory::set_start after append");
  start_[0] = x;
  start_[1] = y;
}

ScanTrajectory::Segment ScanTrajectory::end_state() const {
  Segment e;
  e.t0_s = duration_s_;
  if (segments_.empty()) {
    e.p0[0] = start_[0];
    e.p0[1] = start_[1];
    return e;
  }
  const TrajectoryPoint p = eval(segments_.back(), segments_.back().duration_s);
  for (int i = 0; i < 2; ++i) {
    e.p0[i] = p.position_m[i];
    e.v0[i] = p.velocity_m_s[i];
    e.a0[i] = p.acceleration_m_s2[i];
  }
  return e;
}

void ScanTrajectory::snap_velocity(int axis, double v) {
  snap_[axis] = true;
  snap_v_[axis] = v;
}

void ScanTrajectory::append(double duration, double jx, double jy, int region) {
  if (!(duration >= 0.0) || !std::isfinite(duration))
    throw std::logic_error("ScanTrajectory::append: bad duration");
  if (duration == 0.0) return;
  Segment s = end_state();
  // Remove floating-point residue of a completed S-curve (|a| < 1e-12 m/s^2 is exactly zero).
  for (int i = 0; i < 2; ++i) {
    if (std::abs(s.a0[i]) < 1e-12) s.a0[i] = 0.0;
    if (snap_[i]) {
      if (std::abs(s.v0[i] - snap_v_[i]) > 1e-9) throw std::logic_error("ScanTrajectory: velocity snap too large");
      s.v0[i] = snap_v_[i];
      snap_[i] = false;
    }
  }
  s.t0_s = duration_s_;
  s.duration_s = duration;
  s.jerk[0] = jx;
  s.jerk[1] = jy;
  s.region = region;
  segments_.push_back(s);
  duration_s_ += duration;
}

TrajectoryPoint ScanTrajectory::eval(const Segment& s, double t) const {
  TrajectoryPoint p;
  for (int i = 0; i < 2; ++i) {
    p.position_m[i] = s.p0[i] + t * (s.v0[i] + t * (0.5 * s.a0[i] + t * s.jerk[i] / 6.0));
    p.velocity_m_s[i] = s.v0[i] + t * (s.a0[i] + 0.5 * t * s.jerk[i]);
    p.acceleration_m_s2[i] = s.a0[i] + t * s.jerk[i];
    p.jerk_m_s3[i] = s.jerk[i];
  }
  p.region = s.region;
  return p;
}

TrajectoryPoint ScanTrajectory::at(double t) const {
  if (segments_.empty()) {
    TrajectoryPoint p;
    p.position_m[0] = start_[0];
    p.position_m[1] = start_[1];
    return p;
  }
  t = std::clamp(t, 0.0, duration_s_);
  auto it = std::upper_bound(segments_.begin(), segments_.end(), t,
                             [](double tt, const Segment& s) { return tt < s.t0_s; });
  const Segment& s = *(it == segments_.begin() ? it : it - 1);
  return eval(s, std::min(t - s.t0_s, s.duration_s));
}

TrajectoryPoint ScanTrajectory::at(double t, std::size_t& cursor) const {
  if (segments_.empty()) return at(t);
  t = std::clamp(t, 0.0, duration_s_);
  if (cursor >= segments_.size() || segments_[cursor].t0_s > t) cursor = 0;
  while (cursor + 1 < segments_.size() && segments_[cursor + 1].t0_s <= t) ++cursor;
  const Segment& s = segments_[cursor];
  return eval(s, std::min(t - s.t0_s, s.duration_s));
}

namespace {

// Appends a jerk-limited velocity change of one axis (0 = x, 1 = y) from its current velocity to v1.
void velocity_change(ScanTrajectory& traj, int axis, double v1, double a_max, double j_max) {
  const double v0 = traj.end_state().v0[axis];
  const double dv = v1 - v0;
  const SCurve c = s_curve_for_velocity_change(dv, a_max, j_max);
  if (c.total_s() == 0.0) return;
  const double sgn = dv > 0.0 ? 1.0 : -1.0;
  // The triangular case reaches peak j t_j exactly; with a_max it is j * (a_max / j) = a_max.
  const double j = sgn * j_max;
  auto seg = [&](double d, double jerk) {
    traj.append(d, axis == 0 ? jerk : 0.0, axis == 1 ? jerk : 0.0, 0);
  };
  seg(c.t_jerk_s, j);
  seg(c.t_const_s, 0.0);
  seg(c.t_jerk_s, -j);
  traj.snap_velocity(axis, v1);
}

// Rest-to-rest move of one axis by distance d: S-curve to the cruise velocity, cruise, S-curve to 0.
void point_to_point(ScanTrajectory& traj, int axis, double d, double v_max, double a_max, double j_max) {
  if (d == 0.0) return;
  const double dist = std::abs(d);
  // Distance covered by a symmetric velocity change 0 -> v is v * T(v) / 2, twice for up and down.
  auto ramp_distance = [&](double v) { return v * s_curve_for_velocity_change(v, a_max, j_max).total_s(); };
  double v = v_max;
  if (ramp_distance(v) > dist) {
    double lo = 0.0, hi = v_max;
    for (int it = 0; it < 200; ++it) {
      const double mid = 0.5 * (lo + hi);
      (ramp_distance(mid) > dist ? hi : lo) = mid;
    }
    v = lo;
  }
  const double cruise = (dist - ramp_distance(v)) / v;
  const double sgn = d > 0.0 ? 1.0 : -1.0;
  velocity_change(traj, axis, sgn * v, a_max, j_max);
  traj.append(std::max(cruise, 0.0), 0.0, 0.0, 0);
  velocity_change(traj, axis, 0.0, a_max, j_max);
}

}  // namespace

ScanTrajectory make_scan_trajectory(const ScanParams& p) {
  p.validate();
  ScanTrajectory traj;
  traj.set_regions(p.regions);
  traj.set_start(0.0, p.y_start_m);
  const double a = p.max_acceleration_m_s2, j = p.max_jerk_m_s3;
  traj.append(p.lead_in_s, 0, 0, 0);
  double direction = 1.0;
  for (int r = 1; r <= p.regions; ++r) {
    velocity_change(traj, 0, direction * p.velocity_m_s, a, j);
    traj.append(p.settle_s, 0, 0, 0);
    traj.append(p.region_duration_s, 0, 0, r);
    velocity_change(traj, 0, 0.0, a, j);
    if (r < p.regions) {
      point_to_point(traj, 1, p.y_step_m, p.y_max_velocity_m_s, a, j);
      if (p.meander) {
        direction = -direction;
      } else {  // return to x = 0 at rest, then scan in the same direction again
        point_to_point(traj, 0, -traj.end_state().p0[0], p.y_max_velocity_m_s, a, j);
      }
    }
  }
  traj.append(p.lead_out_s, 0, 0, 0);
  return traj;
}

}  // namespace scantwin::twin
