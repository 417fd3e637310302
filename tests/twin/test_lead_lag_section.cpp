// The twin's lead/lag section (issue 20's cascade compensator, twin/peak_filter_section.h): its
// realized FRF against the prewarped Tustin closed form, its time response against a long-double
// first-order direct form, bumpless switching, the bank, and the loop with it against the dense model.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <random>

#include "tests/twin/loop_reference.h"
#include "twin/closed_loop.h"
#include "twin/lead_lag.h"
#include "twin/peak_filter_section.h"
#include "twin/scenario.h"

using namespace scantwin;
using namespace scantwin::twin;
using cd = std::complex<double>;

namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kTs = 1e-4;
const LeadLag kLead = LeadLag::of(2 * kPi * 40.0, 2 * kPi * 120.0);  // ~30 deg at 69 Hz
const LeadLag kLag = LeadLag::of(2 * kPi * 150.0, 2 * kPi * 60.0);

// (1 + s/w_z)/(1 + s/w_p) at s = c (z - 1)/(z + 1), c = w_m / tan(w_m Ts / 2), w_m = sqrt(w_z w_p).
cd tustin_closed_form(const LeadLag& l, double w) {
  const double wm = std::sqrt(l.w_z_rad_s * l.w_p_rad_s), c = wm / std::tan(wm * kTs / 2);
  const cd s = c * cd(0, std::tan(w * kTs / 2));  // c (z-1)/(z+1) on the unit circle
  return (1.0 + s / l.w_z_rad_s) / (1.0 + s / l.w_p_rad_s);
}

// The same Tustin section as a direct form in long double: y = b0 u + b1 u[-1] - a1 y[-1].
struct FirstOrderReference {
  long double b0, b1, a1, u1 = 0, y1 = 0;
  explicit FirstOrderReference(const LeadLag& l) {
    const long double wz = l.w_z_rad_s, wp = l.w_p_rad_s, wm = std::sqrt(wz * wp);
    const long double c = wm / std::tan(wm * kTs / 2);
    const long double a0 = 1 + c / wp;
    b0 = (1 + c / wz) / a0;
    b1 = (1 - c / wz) / a0;
    a1 = (1 - c / wp) / a0;
  }
  double step(double u) {
    const long double y = b0 * u + b1 * u1 - a1 * y1;
    u1 = u;
    y1 = y;
    return static_cast<double>(y);
  }
};
}  // namespace

TEST(LeadLagSection, RealizedFrfMatchesPrewarpedTustinAndIsExactAtTheGeometricMean) {
  for (const LeadLag& l : {kLead, kLag}) {
    for (double f : {0.5, 6.5, 40.0, 69.3, 120.0, 500.0, 2000.0}) {
      const double w = 2 * kPi * f;
      EXPECT_LT(std::abs(lead_lag_section_frf(l, kTs, w) - tustin_closed_form(l, w)), 1e-12 * std::abs(tustin_closed_form(l, w)))
          << f;
    }
    const double wm = std::sqrt(l.w_z_rad_s * l.w_p_rad_s);
    EXPECT_LT(std::abs(lead_lag_section_frf(l, kTs, wm) - lead_lag_frf(wm, l)), 1e-12);
    // gain 1 at DC, w_p / w_z towards Nyquist (continuous: w_p / w_z at infinity)
    EXPECT_NEAR(std::abs(lead_lag_section_frf(l, kTs, 2 * kPi * 1e-3)), 1.0, 1e-9);
  }
  // a lead leads, a lag lags, both where the continuous form does (within 0.5 deg below 200 Hz)
  for (double f : {20.0, 69.3, 200.0}) {
    const double w = 2 * kPi * f;
    EXPECT_GT(std::arg(lead_lag_section_frf(kLead, kTs, w)), 0.0);
    EXPECT_LT(std::arg(lead_lag_section_frf(kLag, kTs, w)), 0.0);
    EXPECT_NEAR(std::arg(lead_lag_section_frf(kLead, kTs, w)), std::arg(lead_lag_frf(w, kLead)), 0.5 * kPi / 180);
  }
}

TEST(LeadLagSection, TimeResponseMatchesLongDoubleDirectForm) {
  PeakFilterSection sec(kLead, kTs);
  FirstOrderReference ref(kLead);
  std::mt19937_64 rng(3);
  std::normal_distribution<double> n(0.0, 1.0);
  double worst = 0.0, scale = 0.0;
  for (int k = 0; k < 50000; ++k) {
    const double u = 2.0 + std::sin(2 * kPi * 70.0 * k * kTs) + 0.1 * n(rng);
    const double y = sec.step(u), r = ref.step(u);
    worst = std::max(worst, std::abs(y - r));
    scale = std::max(scale, std::abs(r));
  }
  EXPECT_GT(scale, 2.0);
  EXPECT_LT(worst, 1e-11 * scale);
  EXPECT_TRUE(sec.is_lead_lag());
}

TEST(LeadLagSection, BumplessOnRetuneKindChangeAndOff) {
  PeakFilterSection sec;
  auto u_at = [](int k) { return 1.5 + std::sin(2 * kPi * 6.54 * k * kTs) + 0.4 * std::sin(2 * kPi * 90 * k * kTs); };
  double y_prev = 0.0, u_prev = 0.0;
  const int k_on = 5000, k_retune = 15000, k_peak = 25000, k_back = 35000, k_off = 45000, n = 55000;
  for (int k = 0; k < n; ++k) {
    if (k == k_on) sec.set(kLead, kTs);
    if (k == k_retune) sec.set(kLag, kTs);
    if (k == k_peak) sec.set(PeakFilter{2 * kPi * 6.54, 0.3, 0.03}, kTs);  // the slot becomes a peak
    if (k == k_back) sec.set(kLead, kTs);                                 // and a lead again
    if (k == k_off) sec.disable(0.05);
    const double u = u_at(k), y = sec.step(u);
    if (k == k_on || k == k_retune || k == k_peak || k == k_back || k == k_off) {
      EXPECT_LE(std::abs(y - y_prev), std::abs(u - u_prev) + 1e-12) << k;
    }
    if (k < k_on || k >= k_off + 500) {
      EXPECT_EQ(y, u) << k;
    }
    y_prev = y;
    u_prev = u;
  }
  // the test can see a bump: the lead's feedthrough g times the input is far above 1e-12
  EXPECT_GT(std::abs(lead_lag_coefficients(kLead, kTs).g * u_at(k_on)), 1e-3);
}

TEST(LeadLagSection, BankPutsTheCompensatorAfterThePeaksAndValidates) {
  PeakFilterBank bank(kTs);
  const PeakFilter p{2 * kPi * 6.54, 0.3, 0.03};
  bank.set(0, 0, p);
  bank.set_compensator(0, kLead);
  bank.set_compensator(2, kLag);
  const double f = 50.0, w = 2 * kPi * f;
  const Vec6c H = bank.frf(f);
  EXPECT_LT(std::abs(H(0) - peak_filter_section_frf(p, kTs, w) * tustin_closed_form(kLead, w)), 1e-12);
  EXPECT_LT(std::abs(H(2) - tustin_closed_form(kLag, w)), 1e-12);
  EXPECT_EQ(H(1), cd(1, 0));
  bank.disable_compensator(2, 0.0);
  EXPECT_FALSE(bank.compensator(2).enabled());
  EXPECT_THROW(bank.set_compensator(6, kLead), std::invalid_argument);
  EXPECT_THROW(bank.set_compensator(0, LeadLag::of(0.0, 10.0)), std::invalid_argument);
  EXPECT_THROW(bank.set_compensator(0, LeadLag::of(10.0, NAN)), std::invalid_argument);
  EXPECT_THROW(bank.set_compensator(0, LeadLag::of(2 * kPi * 6000, 2 * kPi * 6000)), std::invalid_argument);  // > Nyquist
}

TEST(LeadLagSection, LoopWithCascadeAndLeadEqualsDenseClosedLoop) {
  Scenario s = default_scenario();
  s.disturbances.sensor.noise_rms_count.setZero();  // the dense model is linear and noise-free
  s.disturbances.sensor.quantize = false;
  const std::vector<PeakFilterSetting> pf = {{0, 0, {41.1, 0.3, 0.03}}, {0, 1, {2 * kPi * 7.5, 0.2, 0.05}}};
  const std::vector<LeadLagSetting> ll = {{0, kLead}, {1, kLag}};
  const DenseClosedLoop cl = dense_closed_loop(s, pf, ll);
  ClosedLoop loop(s, pf, ll);
  std::mt19937_64 rng(11);
  std::normal_distribution<double> n(0.0, 1.0);
  const test::MaxDeviation m = test::compare_with_dense(loop, cl, 20000, [&](int k, Vec6& r, Vec6& f) {
    r[0] = 50.0 * std::sin(2 * kPi * 7.0 * k * 1e-4);
    for (int i = 0; i < 2; ++i) f[i] = n(rng);
  });
  EXPECT_GT(m.max_ref, 1.0);
  EXPECT_LT(m.max_err, 1e-7 * m.max_ref);
  // and two lead/lags on one axis are refused
  EXPECT_THROW(ClosedLoop(s, pf, {{0, kLead}, {0, kLag}}), std::invalid_argument);
}
