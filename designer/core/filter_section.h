// One section of a per-axis filter cascade F_l(s) = prod_k F_lk(s) (issue 20, beyond the paper's single
// filter): a peak filter (paper eq. 1) or a phase lead/lag compensator (1 + s/w_z) / (1 + s/w_p).
//
// Both are N(s) / D(s) with N and D affine in the section's coefficients at a fixed frequency, which is
// what keeps every constraint (eqs. 19-21) a difference of convex functions of one section's
// coefficients with the other sections fixed (designer/core/cascade.h):
//   peak, the (a, b, c) form:  F = (s^2 + b s + a) / (s^2 + c s + a),  a = omega^2, b = 2 rho omega,
//                              c = 2 eta omega  (eq. 1 with omega tuned too);
//   lead/lag:                  F = (1 + j w u) / (1 + j w v),  u = 1 / w_z, v = 1 / w_p
//                              (phase lead where w_z < w_p, lag where w_z > w_p; gain 1 at DC).
#pragma once

#include <complex>
#include <vector>

#include "twin/peak_filter.h"

namespace scantwin::designer {

struct FilterSection {
  enum class Kind { Peak, Lead };
  Kind kind = Kind::Peak;
  // Peak (eq. 1): resonance omega (rad/s), damping rho (numerator), eta (denominator), 0 <= beta eta <= rho <= 1.
  double omega_rad_s = 0.0, rho = 0.0, eta = 0.0;
  // Peak: the spectral line it was placed on (rad/s): the centre of omega's tuning band.
  double line_omega_rad_s = 0.0;
  // Lead/lag: zero and pole (rad/s, > 0).
  double w_z_rad_s = 0.0, w_p_rad_s = 0.0;

  static FilterSection peak(const PeakFilter& p, double line_omega_rad_s) {
    FilterSection s;
    s.omega_rad_s = p.omega_rad_s;
    s.rho = p.rho;
    s.eta = p.eta;
    s.line_omega_rad_s = line_omega_rad_s;
    return s;
  }
  static FilterSection lead(double w_z_rad_s, double w_p_rad_s) {
    FilterSection s;
    s.kind = Kind::Lead;
    s.w_z_rad_s = w_z_rad_s;
    s.w_p_rad_s = w_p_rad_s;
    return s;
  }
  PeakFilter as_peak() const { return PeakFilter{omega_rad_s, rho, eta}; }
  const char* kind_name() const { return kind == Kind::Peak ? "peak" : "lead"; }
};

using Cascade = std::vector<FilterSection>;

// F(j w) of one section (w in rad/s).
inline std::complex<double> section_frf(const FilterSection& s, double w_rad_s) {
  if (s.kind == FilterSection::Kind::Peak) return peak_filter_frf(w_rad_s, s.as_peak());
  return std::complex<double>(1.0, w_rad_s / s.w_z_rad_s) / std::complex<double>(1.0, w_rad_s / s.w_p_rad_s);
}

// F(j w) of the whole cascade (1 for an empty one).
inline std::complex<double> cascade_frf(const Cascade& c, double w_rad_s) {
  std::complex<double> f(1.0, 0.0);
  for (const FilterSection& s : c) f *= section_frf(s, w_rad_s);
  return f;
}

}  // namespace scantwin::designer
