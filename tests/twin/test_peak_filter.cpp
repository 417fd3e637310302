// Discrete peak filter section (paper eq. 1): exact gain at omega, accuracy at 6.5 Hz / 10 kHz
// against closed forms and a long-double reference, bumpless switching, validation.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>

#include "twin/peak_filter.h"
#include "twin/peak_filter_section.h"

using namespace scantwin;
using namespace scantwin::twin;
using cd = std::complex<double>;

namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kTs = 1e-4;  // 10 kHz

// Prewarped Tustin closed form: F(s) of eq. 1 at s = c (z-1)/(z+1), with z - 1 computed as
// 2 j sin(th/2) e^{j th/2} (no cancellation near z = 1).
cd tustin_closed_form(const PeakFilter& p, double w) {
  const double th = w * kTs, c = p.omega_rad_s / std::tan(p.omega_rad_s * kTs / 2);
  const cd e = std::exp(cd(0, th / 2));
  const cd s = c * (2.0 * std::sin(th / 2) * cd(0, 1) * e) / (2.0 * std::cos(th / 2) * e);
  const double W = p.omega_rad_s;
  return (s * s + 2 * p.rho * W * s + W * W) / (s * s + 2 * p.eta * W * s + W * W);
}

// Reference realization: direct form II transposed of the Tustin biquad with coefficients
// computed from eq. 1 in the same precision R (long double: the independent reference; double:
// the naive realization the section must beat).
template <class R>
struct DirectFormBiquad {
  R b0, b1, b2, a1, a2, s1 = 0, s2 = 0;
  explicit DirectFormBiquad(const PeakFilter& p) {
    const R W = p.omega_rad_s, T = kTs;
    const R c = W / std::tan(W * T / 2);
    const R a0 = c * c + 2 * p.eta * W * c + W * W;
    b0 = (c * c + 2 * p.rho * W * c + W * W) / a0;
    b1 = 2 * (W * W - c * c) / a0;
    b2 = (c * c - 2 * p.rho * W * c + W * W) / a0;
    a1 = 2 * (W * W - c * c) / a0;
    a2 = (c * c - 2 * p.eta * W * c + W * W) / a0;
  }
  R step(R x) {
    const R y = b0 * x + s1;
    s1 = b1 * x - a1 * y + s2;
    s2 = b2 * x - a2 * y;
    return y;
  }
};
using LongDoubleReference = DirectFormBiquad<long double>;

const PeakFilter kPaper{41.1, 0.02325, 0.011653};  // paper section 4.3
const PeakFilter kSharp{41.1, 0.01, 0.001};         // paper's initial filter: 20 dB
}  // namespace

TEST(PeakFilter, GainIsRhoOverEtaAtOmegaAndOneFarAway) {
  const PeakFilter notch{41.1, 0.005, 0.05};  // rho < eta: a notch (paper, after eq. 1)
  for (const PeakFilter& p : {kPaper, kSharp, PeakFilter{2 * kPi * 300, 0.4, 0.05}, notch}) {
    const cd F = peak_filter_section_frf(p, kTs, p.omega_rad_s);
    EXPECT_NEAR(std::abs(F), p.rho / p.eta, 1e-9 * p.rho / p.eta);
    EXPECT_NEAR(std::arg(F), 0.0, 1e-9);
    EXPECT_NEAR(std::abs(peak_filter_section_frf(p, kTs, 0.0) - 1.0), 0.0, 1e-12);            // DC
    EXPECT_NEAR(std::abs(peak_filter_section_frf(p, kTs, kPi / kTs) - 1.0), 0.0, 1e-9);       // Nyquist
    // |F - 1| = |G| ~ 2 |rho - eta| (w / omega) well below omega
    EXPECT_LT(std::abs(peak_filter_section_frf(p, kTs, p.omega_rad_s / 100) - 1.0), 2.1 * std::abs(p.rho - p.eta) / 100);
    EXPECT_GT(std::abs(peak_filter_section_frf(p, kTs, p.omega_rad_s / 100) - 1.0), 1.9 * std::abs(p.rho - p.eta) / 100);
  }
}

TEST(PeakFilter, RealizedFrfMatchesTustinClosedFormAndContinuousEq1) {
  for (const PeakFilter& p : {kPaper, kSharp}) {
    for (double f : {0.1, 1.0, 5.0, 6.4, 6.5, 6.541, 6.6, 8.0, 30.0, 300.0, 3000.0}) {
      const double w = 2 * kPi * f;
      const cd Fr = peak_filter_section_frf(p, kTs, w);
      const cd Ft = tustin_closed_form(p, w);
      EXPECT_LT(std::abs(Fr - Ft), 1e-10 * std::abs(Ft)) << f;
      // continuous eq. 1: prewarped at omega, the bilinear map is exact at omega and shifts a
      // nearby frequency w by about w ((w T)^2 - (omega T)^2) / 12, which matters relative to the
      // peak's width eta omega: ~1e-6 relative near the peak (measured 9.5e-7 for the paper's
      // filter), and F -> 1 far from it. Asserted: 1e-5 below 100 Hz.
      if (f <= 100.0) {
        const cd Fc = peak_filter_frf(w, p);
        EXPECT_LT(std::abs(Fr - Fc), 1e-5 * std::abs(Fc)) << f;
      }
    }
  }
}

TEST(PeakFilter, LongSineAt6p5HzMatchesSteadyStateAndLongDoubleReference) {
  // 60 s of a 6.5 Hz sine (600k samples, about 30 time constants 1/(eta omega) of the paper's
  // filter): the double section must track a long-double DF-II reference to 1e-10 of the input
  // amplitude over the whole run, and the last 5 s must match the analytic steady state
  // |F(e^{j w T})| sin(w t + arg F).
  const PeakFilter p = kPaper;
  PeakFilterSection sec(p, kTs);
  LongDoubleReference ref(p);
  const double w = 2 * kPi * 6.5;
  const cd Fss = tustin_closed_form(p, w);
  const int n = 600000;
  double max_ref_err = 0.0, max_ss_err = 0.0;
  for (int k = 0; k < n; ++k) {
    const double u = std::sin(w * k * kTs);
    const double y = sec.step(u);
    const long double yr = ref.step(u);
    max_ref_err = std::max(max_ref_err, std::abs(y - static_cast<double>(yr)));
    if (k >= n - 50000) {
      const double yss = std::imag(Fss * std::exp(cd(0, w * k * kTs)));
      max_ss_err = std::max(max_ss_err, std::abs(y - yss));
    }
  }
  EXPECT_LT(max_ref_err, 1e-10);
  EXPECT_LT(max_ss_err, 1e-9 * std::abs(Fss));
}

TEST(PeakFilter, SharpFilterImpulseResponseMatchesLongDouble) {
  // eta = 0.001 at 6.54 Hz: poles at radius 1 - 4.1e-6. 1e6 samples (100 s, 4 time constants).
  PeakFilterSection sec(kSharp, kTs);
  LongDoubleReference ref(kSharp);
  double max_err = 0.0, max_y = 0.0;
  for (int k = 0; k < 1000000; ++k) {
    const double u = k == 0 ? 1.0 : 0.0;
    const double y = sec.step(u);
    const long double yr = ref.step(u);
    max_err = std::max(max_err, std::abs(y - static_cast<double>(yr)));
    if (k > 0) max_y = std::max(max_y, std::abs(y));
  }
  EXPECT_GT(max_y, 1e-5);  // the ringing G part is there (~ 2 (rho - eta) omega T)
  EXPECT_LT(max_err, 1e-9 * max_y);
}

TEST(PeakFilter, BumplessSwitchOnRetuneOff) {
  // Input: offset + 6.54 Hz sine + 80 Hz sine. At every switching sample the output's change must
  // not exceed the input's own change there (|dy| <= |du| + 1e-12).
  PeakFilterSection sec;
  auto u_at = [](int k) {
    const double t = k * kTs;
    return 3.0 + std::sin(2 * kPi * 6.54 * t) + 0.3 * std::sin(2 * kPi * 80 * t);
  };
  double y_prev = 0.0, u_prev = 0.0;
  const int k_on = 10000, k_retune = 40000, k_retune2 = 40001, k_off = 70000, n = 90000;
  double max_dy_other = 0.0;
  for (int k = 0; k < n; ++k) {
    if (k == k_on) sec.set(kPaper, kTs);
    if (k == k_retune) sec.set(PeakFilter{2 * kPi * 7.5, 0.3, 0.02}, kTs);
    if (k == k_retune2) sec.set(kSharp, kTs);  // two retunes in a row
    if (k == k_off) sec.disable(0.05);
    const double u = u_at(k);
    const double y = sec.step(u);
    if (k == k_on || k == k_retune || k == k_retune2 || k == k_off) {
      EXPECT_LE(std::abs(y - y_prev), std::abs(u - u_prev) + 1e-12) << k;
    } else if (k > 0) {
      max_dy_other = std::max(max_dy_other, std::abs(y - y_prev));
    }
    if (k < k_on || k >= k_off + 500) {
      EXPECT_EQ(y, u) << k;  // F = 1 before switching on and after the 50 ms fade
    }
    y_prev = y;
    u_prev = u;
  }
  EXPECT_FALSE(sec.enabled());
  // without bumpless transfer the G state would start at 0 and G's feedthrough would jump:
  // check that the test would see it (g * u at switch-on is far above 1e-12)
  EXPECT_GT(std::abs(peak_filter_coefficients(kPaper, kTs).g * u_at(k_on)), 1e-6);
  EXPECT_GT(max_dy_other, 0.0);
}

TEST(PeakFilter, BankAppliesSectionsInSeriesPerAxis) {
  PeakFilterBank bank(kTs);
  bank.set(0, 0, kPaper);
  bank.set(0, 1, PeakFilter{2 * kPi * 7.5, 0.2, 0.05});
  bank.set(3, 0, kSharp);
  EXPECT_EQ(bank.slots(0), 2u);
  EXPECT_EQ(bank.slots(1), 0u);
  const double f = 7.0;
  const Vec6c H = bank.frf(f);
  const double w = 2 * kPi * f;
  EXPECT_LT(std::abs(H(0) - tustin_closed_form(kPaper, w) * tustin_closed_form({2 * kPi * 7.5, 0.2, 0.05}, w)), 1e-9);
  EXPECT_LT(std::abs(H(3) - tustin_closed_form(kSharp, w)), 1e-9);
  EXPECT_EQ(H(1), cd(1, 0));
  // time domain: axis 1 passes through unchanged
  Vec6 in = Vec6::Constant(0.7);
  const Vec6 out = bank.step(in);
  EXPECT_EQ(out(1), 0.7);
  EXPECT_THROW(bank.set(6, 0, kPaper), std::invalid_argument);
  EXPECT_THROW(bank.disable(2, 0), std::invalid_argument);
}

TEST(PeakFilter, ValidateRejectsNonPhysicalParameters) {
  EXPECT_THROW(validate_peak_filter({0.0, 0.1, 0.01}, kTs), std::invalid_argument);
  EXPECT_THROW(validate_peak_filter({kPi / kTs, 0.1, 0.01}, kTs), std::invalid_argument);  // Nyquist
  EXPECT_THROW(validate_peak_filter({-41.1, 0.1, 0.01}, kTs), std::invalid_argument);
  EXPECT_THROW(validate_peak_filter({41.1, 1.2, 0.01}, kTs), std::invalid_argument);
  EXPECT_THROW(validate_peak_filter({41.1, 0.1, -0.01}, kTs), std::invalid_argument);
  EXPECT_THROW(validate_peak_filter({41.1, 0.1, 1.0}, kTs), std::invalid_argument);
  EXPECT_THROW(validate_peak_filter({std::nan(""), 0.1, 0.01}, kTs), std::invalid_argument);
  EXPECT_THROW(validate_peak_filter({41.1, 0.1, 0.01}, 0.0), std::invalid_argument);
  PeakFilterSection s;
  EXPECT_THROW(s.set({41.1, 0.1, INFINITY}, kTs), std::invalid_argument);
  EXPECT_FALSE(s.enabled());
  EXPECT_NO_THROW(validate_peak_filter({41.1, 0.01, 0.05}, kTs));  // notch (rho < eta) accepted
}

TEST(PeakFilter, DeltaCoupledFormBeatsNaiveDirectFormByOrdersOfMagnitude) {
  // 100 s of offset + 6.5 Hz sine through the sharp filter: the naive double-precision DF-II
  // (coefficients 1 + a1 + a2 ~ 1e-7 lost to rounding) deviates from the long-double reference
  // by ~3e-9; the cancellation-free delta/coupled section must be >= 1000 x closer.
  PeakFilterSection sec(kSharp, kTs);
  DirectFormBiquad<double> naive(kSharp);
  LongDoubleReference ref(kSharp);
  const double w = 2 * kPi * 6.5;
  double e_sec = 0.0, e_naive = 0.0;
  for (int k = 0; k < 1000000; ++k) {
    const double u = 0.5 + std::sin(w * k * kTs);
    const long double r = ref.step(u);
    e_sec = std::max(e_sec, static_cast<double>(std::fabs(sec.step(u) - r)));
    e_naive = std::max(e_naive, static_cast<double>(std::fabs(naive.step(u) - r)));
  }
  EXPECT_LT(e_sec, 1e-11);
  EXPECT_LT(1000.0 * e_sec, e_naive);
}
