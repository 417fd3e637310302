// Discrete peak filter, paper eq. (1), as one second-order section, for the twin's servo loop.
//
//   F(s) = (s^2 + 2 rho omega s + omega^2) / (s^2 + 2 eta omega s + omega^2) = 1 + G(s),
//   G(s) = 2 (rho - eta) omega s / (s^2 + 2 eta omega s + omega^2).
//
// Tustin with prewarping at omega (s = c (z - 1)/(z + 1), c = omega / tan(omega Ts / 2)), so
// |F(e^{j omega Ts})| = rho / eta exactly. Near 6.5 Hz at 10 kHz the poles sit at radius
// ~0.99995, so G is realized in a delta (increment) coupled form whose coefficients are computed
// without cancellation:
//   a0 = c^2 + 2 eta omega c + omega^2,  sigma - 1 = -2 omega (omega + eta c) / a0,
//   omega_d = 2 omega c sqrt(1 - eta^2) / a0   (poles sigma +- j omega_d),
//   x[k+1] = x[k] + [[sigma-1, -omega_d], [omega_d, sigma-1]] x[k] + [1, 0]^T u[k],
//   G: y = c1 x1 + c2 x2 + g u,  g = 2 (rho - eta) omega c / a0,
//   c1 = 2 sigma g,  c2 = g ((sigma-1)(sigma+1) - omega_d^2) / omega_d  (needs eta < 1).
// rho < eta (a notch, as the paper notes) is accepted; rho == eta gives F = 1.
//
// Bumpless switching: a change (set on/retune, disable) takes effect at the next step(); there G's
// state is re-initialised (minimum-norm) so that G's output at that sample equals G's output at
// the previous sample; hence the output's change equals the input's own change. disable() holds
// G's last output and fades it to zero with a raised cosine over fade_time_s.
#pragma once

#include <array>
#include <cstddef>
#include <vector>

#include "twin/frequency_response.h"
#include "twin/peak_filter.h"

namespace scantwin::twin {

// Throws std::invalid_argument: finite, 0 < omega < pi / Ts, 0 <= rho <= 1, 0 <= eta < 1, Ts > 0.
void validate_peak_filter(const PeakFilter& p, double Ts_s);

// Coefficients of the realization above (exposed for tests and the dense benchmark model).
struct PeakFilterCoefficients {
  double sigma_minus_1 = 0.0;  // Re(pole) - 1
  double omega_d = 0.0;        // Im(pole)
  double c1 = 0.0, c2 = 0.0;   // output weights of the two states
  double g = 0.0;              // feedthrough of G (F's feedthrough is 1 + g)
};
PeakFilterCoefficients peak_filter_coefficients(const PeakFilter& p, double Ts_s);
// Realized discrete FRF F(e^{j w Ts}) of the section (w in rad/s).
cdouble peak_filter_section_frf(const PeakFilter& p, double Ts_s, double w_rad_s);

class PeakFilterSection {
 public:
  PeakFilterSection() = default;  // disabled: F = 1
  // Enabled, starting from rest (zero state, no bumpless matching): the plain LTI filter.
  PeakFilterSection(const PeakFilter& p, double Ts_s) {
    set(p, Ts_s);
    reinit_pending_ = false;
  }

  double step(double in);
  // Switch on or retune (bumpless at the next step). Validates.
  void set(const PeakFilter& p, double Ts_s);
  // Remove (bumpless: G's last output is held and faded to 0 over fade_time_s, default 0.1 s).
  void disable(double fade_time_s = 0.1);
  void reset();  // hard reset: disabled, zero state (no bumpless transfer)
  bool enabled() const { return enabled_; }
  const PeakFilter& params() const { return p_; }
  double sample_period_s() const { return Ts_; }
  cdouble frf(double w_rad_s) const;  // realized FRF if enabled, else 1

 private:
  PeakFilter p_{};
  double Ts_ = 0.0;
  PeakFilterCoefficients k_{};
  bool enabled_ = false;
  bool reinit_pending_ = false;  // set() called: match G's output at the next step
  double x1_ = 0.0, x2_ = 0.0;   // G's state
  double last_g_out_ = 0.0;      // G's output at the previous step
  // fade-out after disable()
  long fade_n_ = 0, fade_k_ = 0;
  double fade_from_ = 0.0;
};

// Per axis a list of peak filters in series (the diagonal F of eq. 4).
class PeakFilterBank {
 public:
  explicit PeakFilterBank(double Ts_s = 1e-4);
  Vec6 step(const Vec6& in);
  // Switch on/retune filter `slot` of `axis` (slots are created on demand).
  void set(int axis, std::size_t slot, const PeakFilter& p);
  void disable(int axis, std::size_t slot, double fade_time_s = 0.1);
  void reset();
  std::size_t slots(int axis) const;
  const PeakFilterSection& section(int axis, std::size_t slot) const;
  Vec6c frf(double f_hz) const;  // product of the realized sections per axis
  double sample_period_s() const { return Ts_; }

 private:
  double Ts_;
  std::array<std::vector<PeakFilterSection>, kNumAxes> f_;
};

}  // namespace scantwin::twin
