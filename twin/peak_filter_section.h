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
//
// The same section realizes a phase lead/lag (twin/lead_lag.h, issue 20) F = (1 + s/w_z)/(1 + s/w_p)
// = 1 + G, G(s) = k s / (s + w_p), k = w_p / w_z - 1, by Tustin prewarped at w_m = sqrt(w_z w_p)
// (where the lead's phase peaks; c = w_m / tan(w_m Ts / 2)):
//   G(z) = g (z - 1) / (z - sigma),  a0 = c + w_p,  sigma - 1 = -2 w_p / a0,  g = k c / a0,
// i.e. the form above with omega_d = 0, one state: c1 = g (sigma - 1), c2 = 0 (the second state
// stays 0). Bumpless switching and the fade are the same.
#pragma once

#include <array>
#include <cstddef>
#include <vector>

#include "twin/frequency_response.h"
#include "twin/lead_lag.h"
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

// Throws std::invalid_argument: finite, 0 < w_z, w_p and sqrt(w_z w_p) < pi / Ts, Ts > 0 (the kind
// is the sender's word, judged by the twin's check, not here).
void validate_lead_lag(const LeadLag& c, double Ts_s);
// The lead/lag's coefficients in the form above (omega_d = 0, c2 = 0).
PeakFilterCoefficients lead_lag_coefficients(const LeadLag& c, double Ts_s);
// Realized discrete FRF of the lead/lag section (w in rad/s).
cdouble lead_lag_section_frf(const LeadLag& c, double Ts_s, double w_rad_s);

class PeakFilterSection {
 public:
  PeakFilterSection() = default;  // disabled: F = 1
  // Enabled, starting from rest (zero state, no bumpless matching): the plain LTI filter.
  PeakFilterSection(const PeakFilter& p, double Ts_s) {
    set(p, Ts_s);
    reinit_pending_ = false;
  }

  double step(double in);
  // Enabled as a lead/lag, from rest.
  PeakFilterSection(const LeadLag& c, double Ts_s) {
    set(c, Ts_s);
    reinit_pending_ = false;
  }

  // Switch on or retune (bumpless at the next step). Validates.
  void set(const PeakFilter& p, double Ts_s);
  void set(const LeadLag& c, double Ts_s);  // the same, as a lead/lag
  // Remove (bumpless: G's last output is held and faded to 0 over fade_time_s, default 0.1 s).
  void disable(double fade_time_s = 0.1);
  void reset();  // hard reset: disabled, zero state (no bumpless transfer)
  bool enabled() const { return enabled_; }
  bool is_lead_lag() const { return lead_lag_; }
  const PeakFilter& params() const { return p_; }  // a peak section's
  const LeadLag& lead_lag() const { return c_; }   // a lead/lag section's
  double sample_period_s() const { return Ts_; }
  cdouble frf(double w_rad_s) const;  // realized FRF if enabled, else 1

 private:
  void switch_to(const PeakFilterCoefficients& k, double Ts_s);
  PeakFilter p_{};
  LeadLag c_{};
  bool lead_lag_ = false;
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

// Per axis a list of peak filters in series (the diagonal F of eq. 4), then an optional lead/lag
// (the cascade of issue 20).
class PeakFilterBank {
 public:
  explicit PeakFilterBank(double Ts_s = 1e-4);
  Vec6 step(const Vec6& in);
  // Switch on/retune filter `slot` of `axis` (slots are created on demand).
  void set(int axis, std::size_t slot, const PeakFilter& p);
  void disable(int axis, std::size_t slot, double fade_time_s = 0.1);
  // The axis' lead/lag: switch on or retune (bumpless), or remove (faded).
  void set_compensator(int axis, const LeadLag& c);
  void disable_compensator(int axis, double fade_time_s = 0.1);
  const PeakFilterSection& compensator(int axis) const;
  void reset();
  std::size_t slots(int axis) const;
  const PeakFilterSection& section(int axis, std::size_t slot) const;
  Vec6c frf(double f_hz) const;  // product of the realized sections (and lead/lag) per axis
  double sample_period_s() const { return Ts_; }

 private:
  double Ts_;
  std::array<std::vector<PeakFilterSection>, kNumAxes> f_;
  std::array<PeakFilterSection, kNumAxes> comp_;  // disabled: F = 1
};

}  // namespace scantwin::twin
