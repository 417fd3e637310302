#include "stage_sim/scenario/scenario_yaml.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <limits>
#include <set>
#include <sstream>

#include "twin/io/data_files.h"
#include "twin/io/input_file.h"
#include "twin/io/yaml_text.h"

namespace scantwin::stage_sim {

using twin::Scenario;

namespace {

// Allowed interval of a number, with its description for messages.
struct Range {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false, hi_open = false;
  bool contains(double v) const {
    return std::isfinite(v) && (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi);
  }
  std::string describe() const {
    std::ostringstream o;
    o.precision(10);
    if (std::isinf(lo) && std::isinf(hi)) return "must be finite";
    if (std::isinf(hi)) {
      o << "must be " << (lo_open ? "> " : ">= ") << lo;
    } else if (std::isinf(lo)) {
      o << "must be " << (hi_open ? "< " : "<= ") << hi;
    } else {
      o << "must be in " << (lo_open ? "(" : "[") << lo << ", " << hi << (hi_open ? ")" : "]");
    }
    return o.str();
  }
};
const Range kAny{};
const Range kPositive{0.0, std::numeric_limits<double>::infinity(), true, false};
const Range kNonNeg{0.0, std::numeric_limits<double>::infinity(), false, false};
Range closed(double a, double b) { return {a, b, false, false}; }
Range open_closed(double a, double b) { return {a, b, true, false}; }
Range open_open(double a, double b) { return {a, b, true, true}; }

std::string format_double(double v) {
  char buf[40];
  for (int prec : {10, 15, 17}) {
    std::snprintf(buf, sizeof buf, "%.*g", prec, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  std::string s = buf;
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}

// ---- the visitor interface: one description of the schema drives reading and writing ----
class Visitor {
 public:
  virtual ~Visitor() = default;
  virtual bool reading() const = 0;
  virtual void number(const char* key, double& v, const Range& r, const char* unit, bool required = false) = 0;
  virtual void integer(const char* key, int& v, int lo, int hi, const char* unit) = 0;
  virtual void u64(const char* key, std::uint64_t& v, bool required) = 0;
  virtual void boolean(const char* key, bool& v, const char* what) = 0;
  virtual void text(const char* key, std::string& v) = 0;
  virtual void vec(const char* key, double* v, int n, const Range& r, const char* unit) = 0;
  virtual void matrix6(const char* key, Mat6& m, const Range& r, const char* unit) = 0;
  virtual void map(const char* key, const char* comment, const std::function<void(Visitor&)>& body) = 0;
  // A list of maps: resize(n) then body(i) for each element (reading replaces the whole list).
  virtual void list(const char* key, const char* comment, std::size_t& count,
                    const std::function<void(std::size_t)>& resize,
                    const std::function<void(Visitor&, std::size_t)>& body) = 0;
};

void describe_axis_controller(Visitor& v, twin::AxisControllerParams& a) {
  v.number("bandwidth_hz", a.bandwidth_hz, kPositive, "target gain crossover f_c, Hz");
  v.number("nominal_mass", a.nominal_mass, kPositive, "m_n (kg) or J_n (kg m^2) of the nominal model");
  v.number("sensor_gain", a.sensor_gain, kPositive, "k_s, count per m (or rad)");
  v.number("integral_ratio", a.integral_ratio, kNonNeg, "w_i / w_c");
  v.number("derivative_ratio", a.derivative_ratio, kNonNeg, "w_c / w_d (0 = no D)");
  v.number("derivative_filter_ratio", a.derivative_filter_ratio, kPositive, "w_df / w_c");
  v.number("dob_cutoff_hz", a.dob_cutoff_hz, kNonNeg, "DOB Q cut-off, Hz (0 = no DOB)");
  v.number("dob_damping", a.dob_damping, kPositive, "zeta_q");
  v.number("lead_zero_hz", a.lead_zero_hz, kNonNeg, "phase-lead zero, Hz (0 = no lead)");
  v.number("lead_pole_hz", a.lead_pole_hz, kPositive, "phase-lead pole, Hz");
  v.number("notch_hz", a.notch_hz, kNonNeg, "notch, Hz (0 = no notch)");
  v.number("notch_depth", a.notch_depth, open_closed(0.0, 1.0), "gain at the notch frequency (ratio)");
  v.number("notch_width", a.notch_width, kPositive, "zeta_p of the notch");
  v.number("lowpass_hz", a.lowpass_hz, kNonNeg, "2nd-order low-pass, Hz (0 = none)");
  v.number("lowpass_damping", a.lowpass_damping, kPositive, "zeta_lp");
}

void describe_disturbances(Visitor& d, twin::DisturbanceParams& dp) {
  d.integer("update_decimation", dp.update_decimation, 1, 100, "random forces at control_rate / this");
  d.map("cogging", "F = A sin(2 pi x / pitch + phi): line at v / pitch", [&](Visitor& c) {
    c.number("amplitude_N", dp.cogging.amplitude_N, kNonNeg, "A, N");
    c.number("pitch_m", dp.cogging.pitch_m, open_open(1e-4, 1.0), "magnet pitch, m");
    c.number("phase_rad", dp.cogging.phase_rad, kAny, "phi, rad");
    c.vec("coupling", dp.cogging.coupling.data(), 6, kAny, "per axis, N/N or N m/N");
  });
  d.map("gravity_canceller", "coarse stage through the gravity canceller", [&](Visitor& g) {
    auto& gc = dp.gravity_canceller;
    g.number("band_lo_hz", gc.band_lo_hz, kPositive, "Hz");
    g.number("band_hi_hz", gc.band_hi_hz, kPositive, "Hz");
    g.number("band_force_rms_N", gc.band_force_rms_N, kNonNeg, "RMS of the band force, N");
    g.vec("band_coupling", gc.band_coupling.data(), 6, kAny, "per axis");
    g.number("mode_freq_hz", gc.mode_freq_hz, kPositive, "coarse-stage beam mode, Hz");
    g.number("mode_force_amplitude_N", gc.mode_force_amplitude_N, kNonNeg, "at the antinode, N");
    g.number("mode_linewidth_hz", gc.mode_linewidth_hz, closed(0.0, 1.0), "phase-wander FWHM, Hz");
    g.number("beam_length_m", gc.beam_length_m, kPositive, "L, m");
    g.number("beam_center_y_m", gc.beam_center_y_m, kAny, "y_c, m");
    g.vec("mode_coupling", gc.mode_coupling.data(), 6, kAny, "per axis");
  });
  d.map("ground", "ground vibration: broadband + floor modes", [&](Visitor& g) {
    auto& gr = dp.ground;
    g.number("broadband_force_rms_N", gr.broadband_force_rms_N, kNonNeg, "N");
    g.number("broadband_corner_hz", gr.broadband_corner_hz, kPositive, "Hz");
    std::size_t n = gr.floor_modes.size();
    g.list("floor_modes", "resonators driven by white noise", n,
           [&](std::size_t k) { gr.floor_modes.assign(k, twin::FloorMode{}); },
           [&](Visitor& m, std::size_t i) {
             m.number("freq_hz", gr.floor_modes[i].freq_hz, kPositive, "Hz", true);
             m.number("damping", gr.floor_modes[i].damping, open_open(0.0, 1.0), "zeta", true);
             m.number("force_rms_N", gr.floor_modes[i].force_rms_N, kNonNeg, "N", true);
           });
    g.vec("coupling", gr.coupling.data(), 6, kAny, "per axis");
  });
  d.map("sensor", "sensor noise and quantization", [&](Visitor& g) {
    g.vec("noise_rms_count", dp.sensor.noise_rms_count.data(), 6, kNonNeg, "count RMS per axis");
    g.boolean("quantize", dp.sensor.quantize, "round to integer count");
  });
}

void describe_scan(Visitor& c, twin::ScanParams& sc) {
  c.integer("regions", sc.regions, 1, 64, "scan regions R");
  c.number("velocity_m_s", sc.velocity_m_s, open_closed(0.0, 5.0), "scan velocity along x, m/s");
  c.number("region_duration_s", sc.region_duration_s, open_closed(0.0, 3600.0), "s per region");
  c.number("max_acceleration_m_s2", sc.max_acceleration_m_s2, open_closed(0.0, 100.0), "m/s^2");
  c.number("max_jerk_m_s3", sc.max_jerk_m_s3, open_closed(0.0, 1e5), "m/s^3");
  c.number("settle_s", sc.settle_s, closed(0.0, 60.0), "s at constant velocity before a region");
  c.number("lead_in_s", sc.lead_in_s, closed(0.0, 60.0), "s");
  c.number("lead_out_s", sc.lead_out_s, closed(0.0, 60.0), "s");
  c.boolean("meander", sc.meander, "alternate the x direction");
  c.number("y_start_m", sc.y_start_m, closed(-10.0, 10.0), "y of region 1, m");
  c.number("y_step_m", sc.y_step_m, closed(-10.0, 10.0), "y offset between regions, m");
  c.number("y_max_velocity_m_s", sc.y_max_velocity_m_s, open_closed(0.0, 5.0), "m/s");
}

void describe_identification(Visitor& c, twin::IdentificationParams& ip) {
  c.number("f_lo_hz", ip.f_lo_hz, kPositive, "Hz");
  c.number("f_hi_hz", ip.f_hi_hz, kPositive, "Hz");
  c.integer("grid_points", ip.grid_points, 2, 100000, "log-spaced FRF points");
  c.number("period_s", ip.period_s, open_closed(0.0, 600.0), "multisine period, s");
  c.integer("skip_periods", ip.skip_periods, 0, 100, "transient periods discarded");
  c.integer("measure_periods", ip.measure_periods, 2, 1000, "averaged periods");
  c.vec("excitation_rms", ip.excitation_rms.data(), 6, kPositive, "N or N m per input (flat multisine)");
  c.number("boost_corner_hz", ip.boost_corner_hz, kNonNeg, "line amplitude x (corner / f)^2 below it, Hz (0 = flat)");
}

void describe(Visitor& v, Scenario& s) {
  v.text("name", s.name);
  v.u64("seed", s.seed, true);
  v.number("control_rate_hz", s.control_rate_hz, closed(100.0, 1e6), "servo rate, Hz", true);
  if (v.reading()) {
    s.plant.control_sample_period_s = 1.0 / s.control_rate_hz;
  }
  v.number("record_rate_hz", s.record_rate_hz, open_closed(0.0, 1e6), "errors.csv rate, Hz (divides control_rate_hz)");
  v.map("plant", "6-DOF plant (twin/plant.h); count = 1 nm / 1 nrad", [&](Visitor& p) {
    auto& pl = s.plant;
    p.number("mass_x_kg", pl.mass_x_kg, kPositive, "kg");
    p.number("mass_y_kg", pl.mass_y_kg, kPositive, "kg");
    p.number("mass_z_kg", pl.mass_z_kg, kPositive, "kg");
    p.number("inertia_tz_kgm2", pl.inertia_tz_kgm2, kPositive, "kg m^2");
    p.number("inertia_tx_kgm2", pl.inertia_tx_kgm2, kPositive, "kg m^2");
    p.number("inertia_ty_kgm2", pl.inertia_ty_kgm2, kPositive, "kg m^2");
    p.vec("fx_point_m", pl.fx_point_m.data(), 3, closed(-10, 10), "line of action of f_x rel. CoG, m");
    p.vec("fy_point_m", pl.fy_point_m.data(), 3, closed(-10, 10), "m");
    p.vec("fz_point_m", pl.fz_point_m.data(), 3, closed(-10, 10), "m");
    p.vec("sensor_point_m", pl.sensor_point_m.data(), 3, closed(-10, 10), "point of control rel. CoG, m");
    p.matrix6("sensor_crosstalk", pl.sensor_crosstalk, closed(-10, 10), "count per count, rows = outputs");
    p.number("delay_s", pl.delay_s, closed(0.0, 0.1), "actuator + computation delay tau, s");
    p.number("sensor_count_per_m", pl.sensor_count_per_m, kPositive, "count per m");
    p.number("sensor_count_per_rad", pl.sensor_count_per_rad, kPositive, "count per rad");
    std::size_t n = pl.modes.size();
    p.list("modes", "flexible modes", n, [&](std::size_t k) { pl.modes.assign(k, twin::FlexibleMode{}); },
           [&](Visitor& m, std::size_t i) {
             auto& md = pl.modes[i];
             m.number("freq_hz", md.freq_hz, kPositive, "Hz", true);
             m.number("damping", md.damping, closed(0.0, 1.0), "zeta", true);
             m.number("modal_gain", md.modal_gain, kAny, "1/kg or 1/(kg m^2)", true);
             m.vec("shape_in", md.shape_in.data(), 6, kAny, "phi_in per axis input");
             m.vec("shape_out", md.shape_out.data(), 6, kAny, "phi_out per axis output");
           });
  });
  if (v.reading()) s.controller = twin::default_controller_for(s.plant);
  v.map("controller", "fixed diagonal controller per axis (twin/controller.h); defaults from the plant",
        [&](Visitor& c) {
          for (int a = 0; a < kNumAxes; ++a)
            c.map(kAxisNames[static_cast<std::size_t>(a)].data(), nullptr,
                  [&](Visitor& ax) { describe_axis_controller(ax, s.controller.axis[static_cast<std::size_t>(a)]); });
        });
  v.map("disturbances", "input forces (N, N m) and sensor (twin/disturbances.h)",
        [&](Visitor& d) { describe_disturbances(d, s.disturbances); });
  v.map("scan", "meander scan (twin/scan.h)", [&](Visitor& c) { describe_scan(c, s.scan); });
  v.map("identification", "closed-loop multisine FRF experiment (twin/identification.h)",
        [&](Visitor& c) { describe_identification(c, s.identification); });
  v.map("operation", "how stage_sim serve runs the machine (twin/scenario.h OperationParams)", [&](Visitor& c) {
    auto& op = s.operation;
    c.map("safety", "margins a received filter set must keep on the twin's FRF (eqs. 14-15, 21)", [&](Visitor& m) {
      m.number("gm_db", op.safety.gm_db, open_closed(0.0, 40.0), "g_m, dB");
      m.number("pm_deg", op.safety.pm_deg, open_open(0.0, 90.0), "Phi_m, deg");
    });
    c.map("probation", "when the twin takes an applied filter set back (twin/scenario.h OperationParams::Probation)",
          [&](Visitor& m) {
            m.integer("scans", op.probation.scans, 0, 100, "scans watched after a set is applied (0: no probation)");
            m.number("max_rms_rise", op.probation.max_rms_rise, open_closed(0.0, 100.0), "relative RMS rise of any axis");
            m.number("rms_floor_count", op.probation.rms_floor_count, closed(0.0, 1e6), "count, added to the allowed rise");
            m.number("max_control_rms", op.probation.max_control_rms, closed(0.0, 1e9), "N or N m RMS per axis (0: not checked)");
          });
    std::size_t n = op.velocity_schedule.size();
    c.list("velocity_schedule", "scan-velocity changes during a run (scans >= from_scan)", n,
           [&](std::size_t k) { op.velocity_schedule.assign(k, twin::OperationParams::VelocityStep{}); },
           [&](Visitor& m, std::size_t i) {
             m.integer("from_scan", op.velocity_schedule[i].from_scan, 2, 1000000, "first scan id at this velocity");
             m.number("velocity_m_s", op.velocity_schedule[i].velocity_m_s, open_closed(0.0, 5.0), "m/s", true);
           });
    std::size_t nl = op.line_schedule.size();  // twin/disturbance_schedule.h
    c.list("line_schedule", "lines that appear or disappear during a run (scans >= from_scan)", nl,
           [&](std::size_t k) { op.line_schedule.assign(k, twin::LineStep{}); },
           [&](Visitor& m, std::size_t i) {
             m.integer("from_scan", op.line_schedule[i].from_scan, 2, 1000000, "first scan id with this amplitude");
             m.text("line", op.line_schedule[i].line);  // cogging | beam_mode
             m.number("amplitude_N", op.line_schedule[i].amplitude_N, closed(0.0, 1e3), "force amplitude, N (0: gone)", true);
           });
  });
}

// ---- reading ----
class Reader final : public Visitor {
 public:
  Reader(const YAML::Node& node, std::string path, const std::string& file) : node_(node), path_(std::move(path)), file_(file) {
    if (node_ && !node_.IsNull() && !node_.IsMap()) fail(node_, path_.empty() ? "(top level)" : path_, "expected a map");
    if (node_ && node_.IsMap()) {  // duplicates first: yaml-cpp would silently use the first one
      std::set<std::string> seen;
      for (auto it = node_.begin(); it != node_.end(); ++it)
        if (!seen.insert(it->first.Scalar()).second) fail(it->first, full(it->first.Scalar().c_str()), "duplicate key");
    }
  }
  bool reading() const override { return true; }

  [[noreturn]] void fail(const YAML::Node& at, const std::string& key, const std::string& problem) const {
    const int line = at && at.Mark().line >= 0 ? at.Mark().line + 1 : (node_ ? node_.Mark().line + 1 : 0);
    throw ScenarioError(file_ + ":" + std::to_string(line < 0 ? 0 : line) + ": key '" + key + "': " + problem);
  }
  YAML::Node key_node(const char* key) const {
    for (auto it = node_.begin(); it != node_.end(); ++it)
      if (it->first.Scalar() == key) return it->first;
    return node_;
  }
  std::string full(const char* key) const { return path_.empty() ? key : path_ + "." + key; }
  YAML::Node take(const char* key, bool required) {
    used_.insert(key);
    YAML::Node n = (node_ && node_.IsMap()) ? node_[key] : YAML::Node();
    if (!n && required) fail(node_, full(key), "required value missing");
    if (n && n.IsNull()) fail(key_node(key), full(key), "value missing");  // the key's line
    return n;
  }
  double as_number(const YAML::Node& n, const std::string& key) const {
    if (!n.IsScalar()) fail(n, key, "expected a number");
    try {
      const double v = n.as<double>();
      if (!std::isfinite(v)) fail(n, key, "must be finite");
      return v;
    } catch (const YAML::BadConversion&) {
      fail(n, key, "expected a number, got '" + n.Scalar() + "'");
    }
  }
  void number(const char* key, double& v, const Range& r, const char*, bool required) override {
    const YAML::Node n = take(key, required);
    if (!n) return;
    const double x = as_number(n, full(key));
    if (!r.contains(x)) fail(n, full(key), r.describe() + " (got " + n.Scalar() + ")");
    v = x;
  }
  void integer(const char* key, int& v, int lo, int hi, const char*) override {
    const YAML::Node n = take(key, false);
    if (!n) return;
    long long x = 0;
    if (!n.IsScalar()) fail(n, full(key), "expected an integer");
    try {
      x = n.as<long long>();
    } catch (const YAML::BadConversion&) {
      fail(n, full(key), "expected an integer, got '" + n.Scalar() + "'");
    }
    if (x < lo || x > hi)
      fail(n, full(key), "must be in " + std::to_string(lo) + ".." + std::to_string(hi) + " (got " + n.Scalar() + ")");
    v = static_cast<int>(x);
  }
  void u64(const char* key, std::uint64_t& v, bool required) override {
    const YAML::Node n = take(key, required);
    if (!n) return;
    if (!n.IsScalar() || n.Scalar().empty() || n.Scalar()[0] == '-') fail(n, full(key), "expected a non-negative integer");
    try {
      v = n.as<std::uint64_t>();
    } catch (const YAML::BadConversion&) {
      fail(n, full(key), "expected a non-negative integer, got '" + n.Scalar() + "'");
    }
  }
  void boolean(const char* key, bool& v, const char*) override {
    const YAML::Node n = take(key, false);
    if (!n) return;
    if (!n.IsScalar()) fail(n, full(key), "expected true or false");
    try {
      v = n.as<bool>();
    } catch (const YAML::BadConversion&) {
      fail(n, full(key), "expected true or false, got '" + n.Scalar() + "'");
    }
  }
  void text(const char* key, std::string& v) override {
    const YAML::Node n = take(key, false);
    if (!n) return;
    if (!n.IsScalar()) fail(n, full(key), "expected a string");
    v = n.Scalar();
  }
  void vec(const char* key, double* v, int len, const Range& r, const char*) override {
    const YAML::Node n = take(key, false);
    if (!n) return;
    if (!n.IsSequence() || static_cast<int>(n.size()) != len)
      fail(n, full(key), "expected a list of " + std::to_string(len) + " numbers");
    for (int i = 0; i < len; ++i) {
      const std::string k = full(key) + "[" + std::to_string(i) + "]";
      const double x = as_number(n[static_cast<std::size_t>(i)], k);
      if (!r.contains(x)) fail(n[static_cast<std::size_t>(i)], k, r.describe());
      v[i] = x;
    }
  }
  void matrix6(const char* key, Mat6& m, const Range& r, const char*) override {
    const YAML::Node n = take(key, false);
    if (!n) return;
    if (!n.IsSequence() || n.size() != 6) fail(n, full(key), "expected 6 rows of 6 numbers");
    for (int i = 0; i < 6; ++i) {
      const YAML::Node row = n[static_cast<std::size_t>(i)];
      const std::string k = full(key) + "[" + std::to_string(i) + "]";
      if (!row.IsSequence() || row.size() != 6) fail(row, k, "expected a row of 6 numbers");
      for (int j = 0; j < 6; ++j) {
        const std::string kk = k + "[" + std::to_string(j) + "]";
        const double x = as_number(row[static_cast<std::size_t>(j)], kk);
        if (!r.contains(x)) fail(row[static_cast<std::size_t>(j)], kk, r.describe());
        m(i, j) = x;
      }
    }
  }
  void map(const char* key, const char*, const std::function<void(Visitor&)>& body) override {
    const YAML::Node n = take(key, false);
    if (!n) return;
    if (!n.IsMap()) fail(n, full(key), "expected a map");
    Reader sub(n, full(key), file_);
    body(sub);
    sub.finish();
  }
  void list(const char* key, const char*, std::size_t&, const std::function<void(std::size_t)>& resize,
            const std::function<void(Visitor&, std::size_t)>& body) override {
    const YAML::Node n = take(key, false);
    if (!n) return;
    if (!n.IsSequence()) fail(n, full(key), "expected a list");
    resize(n.size());
    for (std::size_t i = 0; i < n.size(); ++i) {
      const std::string k = full(key) + "[" + std::to_string(i) + "]";
      if (!n[i].IsMap()) fail(n[i], k, "expected a map");
      Reader sub(n[i], k, file_);
      body(sub, i);
      sub.finish();
    }
  }
  void finish() const {
    if (!node_ || !node_.IsMap()) return;
    std::set<std::string> seen;
    for (auto it = node_.begin(); it != node_.end(); ++it) {
      const std::string k = it->first.Scalar();
      if (!seen.insert(k).second) fail(it->first, full(k.c_str()), "duplicate key");
      if (!used_.count(k)) fail(it->first, full(k.c_str()), "unknown key");
    }
  }

 private:
  YAML::Node node_;
  std::string path_;
  const std::string& file_;
  std::set<std::string> used_;
};

// ---- writing ----
class Writer final : public Visitor {
 public:
  explicit Writer(YAML::Emitter& e) : e_(e) {}
  bool reading() const override { return false; }
  void comment(const char* c) {
    if (c && *c) e_ << YAML::Comment(c);
  }
  void number(const char* key, double& v, const Range&, const char* unit, bool) override {
    e_ << YAML::Key << key << YAML::Value << format_double(v);
    comment(unit);
  }
  void integer(const char* key, int& v, int, int, const char* unit) override {
    e_ << YAML::Key << key << YAML::Value << v;
    comment(unit);
  }
  void u64(const char* key, std::uint64_t& v, bool) override { e_ << YAML::Key << key << YAML::Value << v; }
  void boolean(const char* key, bool& v, const char* what) override {
    e_ << YAML::Key << key << YAML::Value << (v ? "true" : "false");
    comment(what);
  }
  void text(const char* key, std::string& v) override {
    e_ << YAML::Key << key << YAML::Value << YAML::DoubleQuoted << v;
  }
  void vec(const char* key, double* v, int n, const Range&, const char* unit) override {
    e_ << YAML::Key << key << YAML::Value << YAML::Flow << YAML::BeginSeq;
    for (int i = 0; i < n; ++i) e_ << format_double(v[i]);
    e_ << YAML::EndSeq;
    comment(unit);
  }
  void matrix6(const char* key, Mat6& m, const Range&, const char* unit) override {
    e_ << YAML::Key << key;
    comment(unit);
    e_ << YAML::Value << YAML::BeginSeq;
    for (int i = 0; i < 6; ++i) {
      e_ << YAML::Flow << YAML::BeginSeq;
      for (int j = 0; j < 6; ++j) e_ << format_double(m(i, j));
      e_ << YAML::EndSeq;
    }
    e_ << YAML::EndSeq;
  }
  void map(const char* key, const char* c, const std::function<void(Visitor&)>& body) override {
    e_ << YAML::Key << key;
    comment(c);
    e_ << YAML::Value << YAML::BeginMap;
    body(*this);
    e_ << YAML::EndMap;
  }
  void list(const char* key, const char* c, std::size_t& count, const std::function<void(std::size_t)>&,
            const std::function<void(Visitor&, std::size_t)>& body) override {
    e_ << YAML::Key << key;
    comment(c);
    e_ << YAML::Value << YAML::BeginSeq;
    for (std::size_t i = 0; i < count; ++i) {
      e_ << YAML::BeginMap;
      body(*this, i);
      e_ << YAML::EndMap;
    }
    e_ << YAML::EndSeq;
  }

 private:
  YAML::Emitter& e_;
};

}  // namespace

namespace {

// Line (1-based) of the dotted key `path` ("scan.regions", "operation.velocity_schedule[0].from_scan")
// in the document, or of its deepest ancestor the file has (a key left at its default has no line of
// its own); 1 when not even the first part is in the file.
std::size_t line_of_key(const YAML::Node& root, const std::string& path) {
  std::size_t line = 1;
  YAML::Node at = root;
  std::size_t pos = 0;
  while (pos < path.size() && at && at.IsMap()) {
    const std::size_t end = path.find_first_of(".[", pos);
    const std::string key = path.substr(pos, end == std::string::npos ? std::string::npos : end - pos);
    YAML::Node next;
    for (auto it = at.begin(); it != at.end(); ++it)
      if (it->first.Scalar() == key) {
        if (it->first.Mark().line >= 0) line = static_cast<std::size_t>(it->first.Mark().line) + 1;
        next = it->second;
      }
    if (!next) break;
    at = next;
    pos = end == std::string::npos ? path.size() : end;
    while (pos < path.size() && path[pos] == '[') {  // list indices
      const std::size_t close = path.find(']', pos);
      if (close == std::string::npos || !at.IsSequence()) return line;
      const std::size_t i = std::stoul(path.substr(pos + 1, close - pos - 1));
      if (i >= at.size()) return line;
      at = at[i];
      if (at.Mark().line >= 0) line = static_cast<std::size_t>(at.Mark().line) + 1;
      pos = close + 1;
    }
    if (pos < path.size() && path[pos] == '.') ++pos;
  }
  return line;
}

// The largest run the loader accepts, so that no allocation fails after the simulation started
// (fftw_malloc of a 6e8-sample period) and the exported errors.csv stays readable by the designer
// (io::kMaxCsvBytes = 1 GiB at ~160 bytes a row).
constexpr double kMaxIdentificationPeriodSamples = 8388608.0;  // 2^23 control samples per multisine period
constexpr double kMaxRecordedScanSamples = 5e6;                // errors.csv rows of one scan

void check_resource_bounds(const Scenario& s, const YAML::Node& root, const std::string& name) {
  auto fail = [&](const std::string& key, const std::string& problem) {
    throw ScenarioError(name + ":" + std::to_string(line_of_key(root, key)) + ": key '" + key + "': " + problem);
  };
  const double period_samples = s.identification.period_s * s.control_rate_hz;
  if (period_samples > kMaxIdentificationPeriodSamples)
    fail("identification.period_s", "period_s x control_rate_hz = " + std::to_string(static_cast<long long>(period_samples)) +
                                         " samples per multisine period, more than 2^23 = 8388608 (its FFTs would not fit in memory)");
  const double recorded = s.scan.regions * s.scan.region_duration_s * s.record_rate_hz;
  if (recorded > kMaxRecordedScanSamples)
    fail("scan.region_duration_s", "regions x region_duration_s x record_rate_hz = " +
                                       std::to_string(static_cast<long long>(recorded)) +
                                       " recorded samples per scan, more than 5e6 (errors.csv would exceed 1 GiB)");
}

}  // namespace

twin::Scenario parse_scenario_yaml(const std::string& text, const std::string& name) {
  YAML::Node root;
  try {
    root = io::load_single_yaml_document(text, name, "a scenario");
  } catch (const io::DataError& e) {
    throw ScenarioError(e.what());
  }
  if (!root || root.IsNull()) throw ScenarioError(name + ":1: key 'seed': required value missing (empty file)");
  if (!root.IsMap()) throw ScenarioError(name + ":1: key '(top level)': expected a map");
  Scenario s = twin::default_scenario();
  Reader r(root, "", name);
  // twin's validate() names the field "[scenario.|PlantParams.]a.b: problem": the line is that key's.
  const auto inconsistent = [&](const std::string& msg) {
    std::string key = msg.substr(0, msg.find(':'));
    if (key.rfind("scenario.", 0) == 0) key = key.substr(9);
    if (key.rfind("PlantParams.", 0) == 0) key = "plant." + key.substr(12);
    const std::size_t line = key.find(' ') == std::string::npos ? line_of_key(root, key) : 1;
    return ScenarioError(name + ":" + std::to_string(line) + ": inconsistent scenario: " + msg);
  };
  try {
    describe(r, s);
  } catch (const ScenarioError&) {
    throw;
  } catch (const std::invalid_argument& e) {
    // The controller's defaults are derived from the plant as read, and that validates the plant
    // (twin/controller.cpp default_controller_for): a cross-field error found there (fuzz_scenario_yaml).
    throw inconsistent(e.what());
  }
  // Top-level `expect:` and `design:` belong to `twin regress` (monitor/regress/expectations.h), which
  // validates them strictly; the twin accepts them unvalidated.
  r.take("expect", false);
  r.take("design", false);
  r.finish();
  try {
    s.validate();
  } catch (const std::invalid_argument& e) {
    throw inconsistent(e.what());
  }
  check_resource_bounds(s, root, name);
  return s;
}

twin::Scenario load_scenario_file(const std::string& path) {
  std::string text;
  try {
    text = io::read_input_file(path, io::kMaxSettingsBytes);  // once, whole: no device, no FIFO without writer
  } catch (const io::DataError& e) {
    throw ScenarioError(e.what());
  }
  return parse_scenario_yaml(text, path);
}

std::string resolved_scenario_yaml(const twin::Scenario& s_in) {
  Scenario s = s_in;
  YAML::Emitter e;
  e << YAML::Comment("ScanTwin scenario, fully resolved (every value explicit). Units in the comments; "
                     "count = 1 nm (x, y, z) or 1 nrad (tz, tx, ty).");
  e << YAML::BeginMap;
  Writer w(e);
  describe(w, s);
  e << YAML::EndMap;
  if (!e.good()) throw std::logic_error(std::string("resolved_scenario_yaml: emitter error: ") + e.GetLastError());
  return std::string(e.c_str()) + "\n";
}

void write_resolved_scenario(const std::string& path, const twin::Scenario& s) {
  io::write_file_atomically(path, resolved_scenario_yaml(s));
}

}  // namespace scantwin::stage_sim
