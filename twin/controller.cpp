#include "twin/controller.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace scantwin::twin {

namespace {

constexpr double kPi = 3.14159265358979323846;

void require(bool ok, const std::string& field, const std::string& what) {
  if (!ok) throw std::invalid_argument("AxisControllerParams." + field + ": " + what);
}

// C_dob(s) for loop gain K (section comment in controller.h): (C_pid + Q P_n^-1) / (1 - Q).
TransferFunction pid_dob_tf(const AxisControllerParams& a, double K) {
  const double wc = 2.0 * kPi * a.bandwidth_hz;
  const double wi = a.integral_ratio * wc;
  TransferFunction pid{{K}, {1.0}};
  if (wi > 0.0) pid = pid + TransferFunction{{K * wi}, {1.0, 0.0}};
  if (a.derivative_ratio > 0.0) {
    const double wdf = a.derivative_filter_ratio * wc;
    pid = pid + TransferFunction{{K * a.derivative_ratio / wc, 0.0}, {1.0 / wdf, 1.0}};
  }
  if (!(a.dob_cutoff_hz > 0.0)) return pid;
  const double wq = 2.0 * kPi * a.dob_cutoff_hz, zq = a.dob_damping;
  const std::vector<double> qden{1.0, 2.0 * zq * wq, wq * wq};  // s^2 + 2 zeta_q w_q s + w_q^2
  const double inv_pn = a.nominal_mass / a.sensor_gain;          // P_n^-1 = (m_n / k_s) s^2
  // numerator: N_pid qden + (m_n/k_s) w_q^2 s^2 D_pid ; denominator: D_pid s (s + 2 zeta_q w_q)
  const std::vector<double> num =
      polyadd(polymul(pid.num, qden), polymul({inv_pn * wq * wq, 0.0, 0.0}, pid.den));
  const std::vector<double> den = polymul(pid.den, {1.0, 2.0 * zq * wq, 0.0});
  return {num, den};
}

std::vector<ControllerFactor> shaping_factors(const AxisControllerParams& a) {
  std::vector<ControllerFactor> f;
  if (a.lead_zero_hz > 0.0) {
    const double wz = 2.0 * kPi * a.lead_zero_hz, wp = 2.0 * kPi * a.lead_pole_hz;
    f.push_back({"lead", TransferFunction{{1.0 / wz, 1.0}, {1.0 / wp, 1.0}}, std::sqrt(wz * wp)});
  }
  if (a.notch_hz > 0.0) {
    const double wn = 2.0 * kPi * a.notch_hz, zp = a.notch_width, zz = a.notch_depth * a.notch_width;
    f.push_back({"notch", TransferFunction{{1.0, 2.0 * zz * wn, wn * wn}, {1.0, 2.0 * zp * wn, wn * wn}}, wn});
  }
  if (a.lowpass_hz > 0.0) {
    const double wl = 2.0 * kPi * a.lowpass_hz, zl = a.lowpass_damping;
    f.push_back({"lowpass", TransferFunction{{wl * wl}, {1.0, 2.0 * zl * wl, wl * wl}}, wl});
  }
  return f;
}

}  // namespace

void AxisControllerParams::validate(double Ts_s) const {
  if (!(Ts_s > 0.0) || !std::isfinite(Ts_s)) throw std::invalid_argument("ControllerParams.sample_period_s: must be finite and > 0");
  const double fN = 0.5 / Ts_s;
  auto fin = [](double v) { return std::isfinite(v); };
  require(fin(bandwidth_hz) && bandwidth_hz > 0.0 && bandwidth_hz < fN, "bandwidth_hz", "must lie in (0, Nyquist) Hz");
  require(fin(nominal_mass) && nominal_mass > 0.0, "nominal_mass", "must be finite and > 0 (kg or kg m^2)");
  require(fin(sensor_gain) && sensor_gain > 0.0, "sensor_gain", "must be finite and > 0 (count per m or rad)");
  require(fin(integral_ratio) && integral_ratio >= 0.0, "integral_ratio", "must be finite and >= 0");
  require(fin(derivative_ratio) && derivative_ratio >= 0.0, "derivative_ratio", "must be finite and >= 0");
  require(fin(derivative_filter_ratio) && derivative_filter_ratio > 0.0, "derivative_filter_ratio", "must be finite and > 0");
  require(fin(dob_cutoff_hz) && dob_cutoff_hz >= 0.0 && dob_cutoff_hz < bandwidth_hz, "dob_cutoff_hz",
          "must lie in [0, bandwidth_hz) Hz (0 disables the DOB)");
  require(fin(dob_damping) && dob_damping > 0.0, "dob_damping", "must be finite and > 0");
  require(fin(lead_zero_hz) && lead_zero_hz >= 0.0, "lead_zero_hz", "must be finite and >= 0 Hz (0 disables the lead)");
  if (lead_zero_hz > 0.0)
    require(fin(lead_pole_hz) && lead_pole_hz > lead_zero_hz && lead_pole_hz < fN, "lead_pole_hz",
            "must lie in (lead_zero_hz, Nyquist) Hz");
  require(fin(notch_hz) && notch_hz >= 0.0 && notch_hz < fN, "notch_hz", "must lie in [0, Nyquist) Hz (0 disables the notch)");
  require(fin(notch_depth) && notch_depth >= 0.0 && notch_depth <= 1.0, "notch_depth", "must lie in [0, 1]");
  require(fin(notch_width) && notch_width > 0.0, "notch_width", "must be finite and > 0");
  require(fin(lowpass_hz) && lowpass_hz >= 0.0 && lowpass_hz < fN, "lowpass_hz", "must lie in [0, Nyquist) Hz (0 disables it)");
  require(fin(lowpass_damping) && lowpass_damping > 0.0, "lowpass_damping", "must be finite and > 0");
}

void ControllerParams::validate() const {
  for (int l = 0; l < kNumAxes; ++l) {
    try {
      axis[l].validate(sample_period_s);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument("ControllerParams.axis[" + axis_name(l) + "]: " + e.what());
    }
  }
}

double axis_controller_gain(const AxisControllerParams& a) {
  const double wc = 2.0 * kPi * a.bandwidth_hz;
  const cdouble s(0.0, wc);
  const cdouble Pn = a.sensor_gain / (a.nominal_mass * s * s);
  cdouble rest(1.0, 0.0);
  for (const auto& f : shaping_factors(a)) rest *= f.tf.eval(s);
  // X(K) = P_n C(K) is affine in K: X(K) = B + K A; solve |B + K A| = 1 for K > 0.
  const cdouble B = Pn * pid_dob_tf(a, 0.0).eval(s) * rest;
  const cdouble A = Pn * pid_dob_tf(a, 1.0).eval(s) * rest - B;
  const double a2 = std::norm(A), a1 = 2.0 * std::real(A * std::conj(B)), a0 = std::norm(B) - 1.0;
  if (!(a0 < 0.0))
    throw std::invalid_argument("axis_controller_gain: the DOB alone already exceeds unit loop gain at bandwidth_hz (lower dob_cutoff_hz)");
  const double K = (-a1 + std::sqrt(a1 * a1 - 4.0 * a2 * a0)) / (2.0 * a2);
  if (!(K > 0.0) || !std::isfinite(K)) throw std::logic_error("axis_controller_gain: no positive loop gain");
  return K;
}

std::vector<ControllerFactor> axis_controller_factors(const AxisControllerParams& a) {
  std::vector<ControllerFactor> f;
  f.push_back({"pid_dob", pid_dob_tf(a, axis_controller_gain(a)), 2.0 * kPi * a.bandwidth_hz});
  for (auto& g : shaping_factors(a)) f.push_back(g);
  return f;
}

cdouble axis_controller_frf(const AxisControllerParams& a, double f_hz) {
  if (!(f_hz > 0.0) || !std::isfinite(f_hz)) throw std::invalid_argument("axis_controller_frf: f_hz must be finite and > 0");
  cdouble c(1.0, 0.0);
  for (const auto& f : axis_controller_factors(a)) c *= f.tf.frf(2.0 * kPi * f_hz);
  return c;
}

SosCascade axis_controller_sos(const AxisControllerParams& a, double Ts_s) {
  a.validate(Ts_s);
  SosCascade all;
  all.Ts_s = Ts_s;
  for (const auto& f : axis_controller_factors(a)) {
    SosCascade part = tustin_prewarped(f.tf, Ts_s, f.prewarp_rad_s);
    all.gain *= part.gain;
    all.sections.insert(all.sections.end(), part.sections.begin(), part.sections.end());
  }
  return all;
}

namespace {
// Default loop shape relative to the crossover f_c (see default_controller_for).
constexpr double kDobCutoffRatio = 8.0 / 30.0;  // f_q / f_c
constexpr double kLeadSpread = 2.5;             // f_c / f_z = f_p / f_c
}  // namespace

ControllerParams default_controller_for(const PlantParams& plant) {
  plant.validate();
  ControllerParams c;
  c.sample_period_s = plant.control_sample_period_s;
  const Vec6 m = plant.rigid_body_mass(), k = plant.sensor_gain();
  for (int l = 0; l < kNumAxes; ++l) {
    AxisControllerParams& a = c.axis[l];
    a.bandwidth_hz = 30.0;
    a.nominal_mass = m(l);
    a.sensor_gain = k(l);
    // Tuned the way the paper's stage is (section 4.2): margins a little above the design's
    // g_m = 4 dB / Phi_m = 20 deg circle, so that a peak filter's phase lag below f_c is what
    // limits it (the optimum touches the circle, paper Figs. 13-14) rather than rho <= 1.
    // PI(D): integral corner f_c/8, no separate D term by default (the phase lead is the
    // filtered derivative action; derivative_ratio > 0 adds one); DOB Q cutoff 0.27 f_c (8 Hz at
    // 30 Hz: more low-frequency stiffness against the 5-10 Hz coarse-stage band, its integrator
    // costs ~9 deg at f_c); lead f_c/2.5 .. 2.5 f_c (+47 deg max at f_c); notch at the dominant
    // mode (-20 dB, zeta_p 0.15: ~4 deg lag at f_c for a mode at 4 f_c). On the default plant
    // this gives GM ~17.5 dB and PM ~37 deg on x (tests/twin/test_controller.cpp). The
    // well-damped tuning of earlier versions (DOB f_c/5, lead f_c/4 .. 4 f_c: GM 21 dB, PM 52 deg)
    // is scenarios/robust_controller.yaml.
    a.integral_ratio = 0.125;
    a.derivative_ratio = 0.0;
    a.derivative_filter_ratio = 8.0;
    a.dob_cutoff_hz = kDobCutoffRatio * a.bandwidth_hz;
    a.dob_damping = 1.0;
    a.lead_zero_hz = a.bandwidth_hz / kLeadSpread;
    a.lead_pole_hz = a.bandwidth_hz * kLeadSpread;
    // notch at the axis' dominant flexible mode (largest modal gain on the diagonal term)
    double best = 0.0;
    for (const FlexibleMode& md : plant.modes) {
      const double w = std::abs(md.modal_gain * md.shape_in(l) * md.shape_out(l));
      if (w > best) {
        best = w;
        a.notch_hz = md.freq_hz;
      }
    }
    a.notch_depth = 0.1;
    a.notch_width = 0.15;
    a.lowpass_hz = 0.0;  // available; off by default (the lead pole and the notch roll C off)
    a.lowpass_damping = 0.7;
  }
  c.validate();
  return c;
}

ControllerFrf controller_frf(const ControllerParams& c, const std::vector<double>& f_hz) {
  c.validate();
  ControllerFrf r;
  r.freq_hz = f_hz;
  std::array<std::vector<ControllerFactor>, kNumAxes> fac;
  for (int l = 0; l < kNumAxes; ++l) fac[l] = axis_controller_factors(c.axis[l]);
  for (std::size_t k = 0; k < f_hz.size(); ++k) {
    if (!(f_hz[k] > 0.0) || !std::isfinite(f_hz[k]) || (k > 0 && !(f_hz[k] > f_hz[k - 1])))
      throw std::invalid_argument("controller_frf: frequencies must be finite, > 0 and strictly increasing");
    Vec6c v;
    for (int l = 0; l < kNumAxes; ++l) {
      cdouble h(1.0, 0.0);
      for (const auto& f : fac[l]) h *= f.tf.frf(2.0 * kPi * f_hz[k]);
      v(l) = h;
    }
    r.C.push_back(v);
  }
  return r;
}

DiagonalController::DiagonalController(const ControllerParams& c) : c_(c) {
  c_.validate();
  for (int l = 0; l < kNumAxes; ++l) filters_[l] = SosFilter(axis_controller_sos(c_.axis[l], c_.sample_period_s));
  std::size_t nsec = 0;
  for (int l = 0; l < kNumAxes; ++l) nsec = std::max(nsec, filters_[l].cascade().sections.size());
  sec_.resize(nsec);
  for (int l = 0; l < kNumAxes; ++l) {
    const SosCascade& c = filters_[l].cascade();
    gain_(l) = c.gain;
    for (std::size_t k = 0; k < nsec; ++k) {
      const Biquad b = k < c.sections.size() ? c.sections[k] : Biquad{};  // Biquad{} = identity
      sec_[k].b0(l) = b.b0;
      sec_[k].b1(l) = b.b1;
      sec_[k].b2(l) = b.b2;
      sec_[k].a1(l) = b.a1;
      sec_[k].a2(l) = b.a2;
    }
  }
  reset();
}

Vec6 DiagonalController::step(const Vec6& e) {
  // Transposed direct form II per section (as SosFilter::step), six axes per section at once.
  Axes x = gain_ * e.array();
  for (std::size_t k = 0; k < sec_.size(); ++k) {
    const Section& c = sec_[k];
    SectionState& s = state_[k];
    const Axes y = c.b0 * x + s.s1;
    s.s1 = c.b1 * x - c.a1 * y + s.s2;
    s.s2 = c.b2 * x - c.a2 * y;
    x = y;
  }
  return x.matrix();
}

void DiagonalController::reset() {
  for (auto& f : filters_) f.reset();
  state_.assign(sec_.size(), SectionState{Axes::Zero(), Axes::Zero()});
}

Vec6c DiagonalController::frf(double f_hz) const {
  Vec6c v;
  for (int l = 0; l < kNumAxes; ++l) v(l) = axis_controller_frf(c_.axis[l], f_hz);
  return v;
}

ControllerFrf DiagonalController::frf(const std::vector<double>& f_hz) const { return controller_frf(c_, f_hz); }

Vec6c DiagonalController::discrete_frf(double f_hz) const {
  Vec6c v;
  for (int l = 0; l < kNumAxes; ++l) v(l) = filters_[l].cascade().frf(2.0 * kPi * f_hz);
  return v;
}

DiscreteStateSpace DiagonalController::state_space() const {
  std::array<DiscreteStateSpace, kNumAxes> p;
  Eigen::Index n = 0;
  for (int l = 0; l < kNumAxes; ++l) {
    p[l] = filters_[l].cascade().state_space();
    n += p[l].states();
  }
  DiscreteStateSpace d;
  d.Ts_s = c_.sample_period_s;
  d.A = Eigen::MatrixXd::Zero(n, n);
  d.B = Eigen::MatrixXd::Zero(n, kNumAxes);
  d.C = Eigen::MatrixXd::Zero(kNumAxes, n);
  d.D = Eigen::MatrixXd::Zero(kNumAxes, kNumAxes);
  Eigen::Index o = 0;
  for (int l = 0; l < kNumAxes; ++l) {
    const Eigen::Index k = p[l].states();
    d.A.block(o, o, k, k) = p[l].A;
    d.B.block(o, l, k, 1) = p[l].B;
    d.C.block(l, o, 1, k) = p[l].C;
    d.D(l, l) = p[l].D(0, 0);
    o += k;
  }
  return d;
}

}  // namespace scantwin::twin
