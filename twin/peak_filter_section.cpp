#include "twin/peak_filter_section.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace scantwin::twin {

namespace {
constexpr double kPi = 3.14159265358979323846;
}

void validate_peak_filter(const PeakFilter& p, double Ts_s) {
  if (!std::isfinite(Ts_s) || !(Ts_s > 0.0)) throw std::invalid_argument("peak filter: sample period Ts must be finite and > 0 s");
  if (!std::isfinite(p.omega_rad_s) || !(p.omega_rad_s > 0.0) || !(p.omega_rad_s * Ts_s < kPi))
    throw std::invalid_argument("peak filter: omega_rad_s = " + std::to_string(p.omega_rad_s) +
                                " must lie in (0, pi/Ts = " + std::to_string(kPi / Ts_s) + ") rad/s");
  if (!std::isfinite(p.rho) || !(p.rho >= 0.0) || !(p.rho <= 1.0))
    throw std::invalid_argument("peak filter: rho = " + std::to_string(p.rho) + " must lie in [0, 1] (eq. 1)");
  if (!std::isfinite(p.eta) || !(p.eta >= 0.0) || !(p.eta < 1.0))
    throw std::invalid_argument("peak filter: eta = " + std::to_string(p.eta) + " must lie in [0, 1) (eq. 1)");
}

PeakFilterCoefficients peak_filter_coefficients(const PeakFilter& p, double Ts_s) {
  validate_peak_filter(p, Ts_s);
  const double w = p.omega_rad_s, eta = p.eta;
  const double c = w / std::tan(0.5 * w * Ts_s);  // prewarped Tustin constant
  const double a0 = c * c + 2.0 * eta * w * c + w * w;  // all terms >= 0: no cancellation
  PeakFilterCoefficients k;
  k.sigma_minus_1 = -2.0 * w * (w + eta * c) / a0;
  k.omega_d = 2.0 * w * c * std::sqrt((1.0 - eta) * (1.0 + eta)) / a0;
  k.g = 2.0 * (p.rho - eta) * w * c / a0;
  const double d = k.sigma_minus_1;
  // G - g = g (2 sigma (z - sigma) + (sigma^2 - 1 - omega_d^2)) / D, both terms of
  // sigma^2 - 1 - omega_d^2 = d (2 + d) - omega_d^2 are negative: no cancellation.
  k.c1 = 2.0 * (1.0 + d) * k.g;
  k.c2 = k.g * (d * (2.0 + d) - k.omega_d * k.omega_d) / k.omega_d;
  return k;
}

void validate_lead_lag(const LeadLag& c, double Ts_s) {
  if (!std::isfinite(Ts_s) || !(Ts_s > 0.0)) throw std::invalid_argument("lead/lag: sample period Ts must be finite and > 0 s");
  if (!std::isfinite(c.w_z_rad_s) || !std::isfinite(c.w_p_rad_s) || !(c.w_z_rad_s > 0.0) || !(c.w_p_rad_s > 0.0))
    throw std::invalid_argument("lead/lag: w_z_rad_s = " + std::to_string(c.w_z_rad_s) + " and w_p_rad_s = " +
                                std::to_string(c.w_p_rad_s) + " must be finite and > 0 rad/s");
  if (!(std::sqrt(c.w_z_rad_s * c.w_p_rad_s) * Ts_s < kPi))
    throw std::invalid_argument("lead/lag: sqrt(w_z w_p) = " + std::to_string(std::sqrt(c.w_z_rad_s * c.w_p_rad_s)) +
                                " rad/s must lie below pi/Ts = " + std::to_string(kPi / Ts_s) + " rad/s");
}

PeakFilterCoefficients lead_lag_coefficients(const LeadLag& c, double Ts_s) {
  validate_lead_lag(c, Ts_s);
  const double wm = std::sqrt(c.w_z_rad_s * c.w_p_rad_s);
  const double cc = wm / std::tan(0.5 * wm * Ts_s);  // prewarped Tustin constant
  const double a0 = cc + c.w_p_rad_s;
  const double k = c.w_p_rad_s / c.w_z_rad_s - 1.0;  // G = k s / (s + w_p)
  PeakFilterCoefficients out;
  out.sigma_minus_1 = -2.0 * c.w_p_rad_s / a0;
  out.omega_d = 0.0;
  out.g = k * cc / a0;
  out.c1 = out.g * out.sigma_minus_1;
  out.c2 = 0.0;
  return out;
}

namespace {
cdouble section_frf(const PeakFilterCoefficients& k, double Ts_s, double w_rad_s) {
  const double th = w_rad_s * Ts_s;
  // z - 1 = e^{j th} - 1 = 2 j sin(th/2) e^{j th/2} (accurate for small th)
  const cdouble zm1 = 2.0 * std::sin(0.5 * th) * cdouble(0.0, 1.0) * std::exp(cdouble(0.0, 0.5 * th));
  const cdouble zs = zm1 - k.sigma_minus_1;  // z - sigma
  const cdouble D = zs * zs + k.omega_d * k.omega_d;
  return 1.0 + k.g + (k.c1 * zs + k.c2 * k.omega_d) / D;
}
}  // namespace

cdouble peak_filter_section_frf(const PeakFilter& p, double Ts_s, double w_rad_s) {
  return section_frf(peak_filter_coefficients(p, Ts_s), Ts_s, w_rad_s);
}

cdouble lead_lag_section_frf(const LeadLag& c, double Ts_s, double w_rad_s) {
  return section_frf(lead_lag_coefficients(c, Ts_s), Ts_s, w_rad_s);
}

void PeakFilterSection::switch_to(const PeakFilterCoefficients& k, double Ts_s) {
  k_ = k;
  Ts_ = Ts_s;
  enabled_ = true;
  reinit_pending_ = true;
  fade_n_ = fade_k_ = 0;
}

void PeakFilterSection::set(const PeakFilter& p, double Ts_s) {
  const PeakFilterCoefficients k = peak_filter_coefficients(p, Ts_s);  // validates
  lead_lag_ = false;
  switch_to(k, Ts_s);
  p_ = p;
}

void PeakFilterSection::set(const LeadLag& c, double Ts_s) {
  const PeakFilterCoefficients k = lead_lag_coefficients(c, Ts_s);  // validates
  lead_lag_ = true;
  switch_to(k, Ts_s);
  c_ = c;
}

void PeakFilterSection::disable(double fade_time_s) {
  if (!std::isfinite(fade_time_s) || fade_time_s < 0.0)
    throw std::invalid_argument("PeakFilterSection::disable: fade_time_s must be finite and >= 0 s");
  if (!enabled_) return;
  enabled_ = false;
  reinit_pending_ = false;
  fade_from_ = last_g_out_;
  fade_k_ = 0;
  fade_n_ = Ts_ > 0.0 ? std::max<long>(1, std::lround(fade_time_s / Ts_)) : 1;
  x1_ = x2_ = 0.0;
}

void PeakFilterSection::reset() {
  enabled_ = false;
  reinit_pending_ = false;
  x1_ = x2_ = 0.0;
  last_g_out_ = 0.0;
  fade_n_ = fade_k_ = 0;
  fade_from_ = 0.0;
}

double PeakFilterSection::step(double u) {
  double yg = 0.0;
  if (enabled_) {
    if (reinit_pending_) {
      // Minimum-norm state with c1 x1 + c2 x2 + g u = G's previous output (bumpless transfer).
      const double r = last_g_out_ - k_.g * u;
      const double n2 = k_.c1 * k_.c1 + k_.c2 * k_.c2;
      if (n2 > 0.0) {
        x1_ = k_.c1 * r / n2;
        x2_ = k_.c2 * r / n2;
      } else {
        x1_ = x2_ = 0.0;  // rho == eta: G == 0
      }
      reinit_pending_ = false;
    }
    yg = k_.c1 * x1_ + k_.c2 * x2_ + k_.g * u;
    const double dx1 = k_.sigma_minus_1 * x1_ - k_.omega_d * x2_ + u;
    const double dx2 = k_.omega_d * x1_ + k_.sigma_minus_1 * x2_;
    x1_ += dx1;
    x2_ += dx2;
  } else if (fade_k_ < fade_n_) {
    yg = fade_from_ * 0.5 * (1.0 + std::cos(kPi * static_cast<double>(fade_k_) / static_cast<double>(fade_n_)));
    ++fade_k_;
  }
  last_g_out_ = yg;
  return u + yg;
}

cdouble PeakFilterSection::frf(double w_rad_s) const {
  if (!enabled_) return {1.0, 0.0};
  return section_frf(k_, Ts_, w_rad_s);
}

PeakFilterBank::PeakFilterBank(double Ts_s) : Ts_(Ts_s) {
  if (!std::isfinite(Ts_s) || !(Ts_s > 0.0)) throw std::invalid_argument("PeakFilterBank: Ts_s must be finite and > 0 s");
}

Vec6 PeakFilterBank::step(const Vec6& in) {
  Vec6 out = in;
  for (int l = 0; l < kNumAxes; ++l) {
    for (auto& s : f_[l]) out(l) = s.step(out(l));
    out(l) = comp_[l].step(out(l));
  }
  return out;
}

void PeakFilterBank::set(int axis, std::size_t slot, const PeakFilter& p) {
  if (axis < 0 || axis >= kNumAxes) throw std::invalid_argument("PeakFilterBank::set: axis index out of range");
  validate_peak_filter(p, Ts_);
  if (slot >= f_[axis].size()) f_[axis].resize(slot + 1);
  f_[axis][slot].set(p, Ts_);
}

void PeakFilterBank::disable(int axis, std::size_t slot, double fade_time_s) {
  if (axis < 0 || axis >= kNumAxes) throw std::invalid_argument("PeakFilterBank::disable: axis index out of range");
  if (slot >= f_[axis].size()) throw std::invalid_argument("PeakFilterBank::disable: no such filter slot");
  f_[axis][slot].disable(fade_time_s);
}

void PeakFilterBank::set_compensator(int axis, const LeadLag& c) {
  if (axis < 0 || axis >= kNumAxes) throw std::invalid_argument("PeakFilterBank::set_compensator: axis index out of range");
  comp_[static_cast<std::size_t>(axis)].set(c, Ts_);
}

void PeakFilterBank::disable_compensator(int axis, double fade_time_s) {
  if (axis < 0 || axis >= kNumAxes) throw std::invalid_argument("PeakFilterBank::disable_compensator: axis index out of range");
  comp_[static_cast<std::size_t>(axis)].disable(fade_time_s);
}

const PeakFilterSection& PeakFilterBank::compensator(int axis) const { return comp_.at(static_cast<std::size_t>(axis)); }

void PeakFilterBank::reset() {
  for (auto& v : f_)
    for (auto& s : v) s.reset();
  for (auto& s : comp_) s.reset();
}

std::size_t PeakFilterBank::slots(int axis) const { return f_.at(static_cast<std::size_t>(axis)).size(); }

const PeakFilterSection& PeakFilterBank::section(int axis, std::size_t slot) const {
  return f_.at(static_cast<std::size_t>(axis)).at(slot);
}

Vec6c PeakFilterBank::frf(double f_hz) const {
  Vec6c v = Vec6c::Ones();
  for (int l = 0; l < kNumAxes; ++l)
    for (const auto& s : f_[l]) v(l) *= s.frf(2.0 * kPi * f_hz);
  for (int l = 0; l < kNumAxes; ++l) v(l) *= comp_[static_cast<std::size_t>(l)].frf(2.0 * kPi * f_hz);
  return v;
}

}  // namespace scantwin::twin
