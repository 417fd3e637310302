// Peak filter, paper eq. (1):
//   F(s) = (s^2 + 2 rho omega s + omega^2) / (s^2 + 2 eta omega s + omega^2) = F_n / F_d,
//   0 <= eta < rho <= 1 (a notch when rho < eta). omega in rad/s.
#pragma once

#include <complex>

namespace scantwin {

// The one filter value from the designer (DesignResult::filter) through filter.json and the filter
// set message to the twin.
struct PeakFilter {
  double omega_rad_s = 0.0;
  double rho = 0.0;
  double eta = 0.0;
};

// Numerator F_n(j w, rho) and denominator F_d(j w, eta) at frequency w (rad/s).
inline std::complex<double> peak_filter_numerator(double w_rad_s, double omega_rad_s, double rho) {
  return {omega_rad_s * omega_rad_s - w_rad_s * w_rad_s, 2.0 * rho * omega_rad_s * w_rad_s};
}
inline std::complex<double> peak_filter_denominator(double w_rad_s, double omega_rad_s, double eta) {
  return {omega_rad_s * omega_rad_s - w_rad_s * w_rad_s, 2.0 * eta * omega_rad_s * w_rad_s};
}
inline std::complex<double> peak_filter_frf(double w_rad_s, const PeakFilter& p) {
  return peak_filter_numerator(w_rad_s, p.omega_rad_s, p.rho) /
         peak_filter_denominator(w_rad_s, p.omega_rad_s, p.eta);
}

}  // namespace scantwin
