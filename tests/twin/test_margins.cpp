// Margins from FRF data against loops with analytic margins; circle condition (eqs. 14-15)
// against a direct geometric construction.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>

#include "twin/frequency_response.h"
#include "twin/margins.h"

using namespace scantwin;
using namespace scantwin::twin;
using cd = std::complex<double>;

namespace {
constexpr double kPi = 3.14159265358979323846;
}

TEST(Margins, ThirdOrderLoopWithAnalyticMargins) {
  // L(s) = K / (s (s + 1)(s + 2)), K = 2. Phase -180 where w^2 = 2: |L| = K / 6 -> GM = 3 (9.542 dB).
  // Gain crossover: w^2 (w^2 + 1)(w^2 + 4) = K^2, solved by bisection; PM = 90 - atan(w) - atan(w/2).
  const double K = 2.0;
  auto L = [&](double w) { const cd s(0, w); return K / (s * (s + 1.0) * (s + 2.0)); };
  double lo = 0.01, hi = 10.0;
  for (int i = 0; i < 200; ++i) {
    const double m = 0.5 * (lo + hi);
    (m * m * (m * m + 1) * (m * m + 4) > K * K ? hi : lo) = m;
  }
  const double wc = 0.5 * (lo + hi);
  const double pm = 90.0 - (std::atan(wc) + std::atan(wc / 2)) * 180.0 / kPi;
  const auto f = log_frequency_grid_hz(0.001, 10.0, 2000);
  std::vector<cd> Ld;
  for (double fk : f) Ld.push_back(L(2 * kPi * fk));
  const LoopMargins m = loop_margins(f, Ld);
  EXPECT_NEAR(m.gain_margin_db, 20 * std::log10(3.0), 0.01);
  EXPECT_NEAR(m.gain_margin_hz, std::sqrt(2.0) / (2 * kPi), 1e-3 * std::sqrt(2.0) / (2 * kPi));
  EXPECT_NEAR(m.phase_margin_deg, pm, 0.05);
  EXPECT_NEAR(m.crossover_hz, wc / (2 * kPi), 1e-3 * wc / (2 * kPi));
  ASSERT_EQ(m.gain_crossovers_hz.size(), 1u);
  EXPECT_TRUE(std::isinf(m.lower_gain_margin_db));
  // min |1 + L| from the data equals the brute-force minimum on a much denser grid
  double md = 1e300;
  for (double fk : log_frequency_grid_hz(0.001, 10.0, 200000)) md = std::min(md, std::abs(1.0 + L(2 * kPi * fk)));
  EXPECT_NEAR(m.min_distance_to_minus1, md, 1e-3);
}

TEST(Margins, IntegratorWithDelay) {
  // L = (w_c / s) e^{-s tau}: crossover exactly w_c, PM = 90 deg - w_c tau, phase crossover at
  // w tau = pi/2 with GM = pi / (2 tau w_c).
  const double wc = 2 * kPi * 30.0, tau = 1e-3;
  const auto f = log_frequency_grid_hz(1.0, 2000.0, 3000);
  std::vector<cd> L;
  for (double fk : f) {
    const cd s(0, 2 * kPi * fk);
    L.push_back(wc / s * std::exp(-s * tau));
  }
  const LoopMargins m = loop_margins(f, L);
  EXPECT_NEAR(m.crossover_hz, 30.0, 1e-6);  // log-log interpolation is exact for 1/s
  EXPECT_NEAR(m.phase_margin_deg, 90.0 - wc * tau * 180.0 / kPi, 0.01);
  EXPECT_NEAR(m.gain_margin_db, 20 * std::log10(kPi / (2 * tau * wc)), 0.01);
  EXPECT_NEAR(m.gain_margin_hz, 1.0 / (4 * tau), 0.05);
  // later phase crossovers (w tau = 5 pi / 2, ...) have smaller |L|: the minimum GM is the first
  EXPECT_GE(m.phase_crossovers_hz.size(), 2u);
}

TEST(Margins, LowerGainMarginOfConditionallyStableLoop) {
  // L = k (s + a)^2 / s^3... with phase starting at -270 and rising above -180 at high gain:
  // L = 1000 (s + 2)^2 / s^3 at w = 0..: crossing of -180 where atan(w/2)*2 = 90 deg -> w = 2,
  // |L(2j)| = 1000 * 8 / 8 = 1000 -> lower gain margin -60 dB.
  const auto f = log_frequency_grid_hz(0.01, 1000.0, 4000);
  std::vector<cd> L;
  for (double fk : f) {
    const cd s(0, 2 * kPi * fk);
    L.push_back(1000.0 * (s + 2.0) * (s + 2.0) / (s * s * s));
  }
  const LoopMargins m = loop_margins(f, L);
  EXPECT_NEAR(m.lower_gain_margin_db, -60.0, 0.01);
  EXPECT_TRUE(std::isinf(m.gain_margin_db));
}

TEST(Margins, CircleConditionMatchesGeometricConstruction) {
  // The circle of eqs. 14-15 passes through -1/g_m (gain margin) and through the two unit-circle
  // points e^{j(180 +- Phi_m)} (phase margin). Construct the circle through these three points
  // directly: centre (-s, 0) with (s - 1/g)^2 = (s - cos Phi)^2 + sin^2 Phi  =>
  // s = (1 - 1/g^2) / (2 (cos Phi - 1/g)), r = s - 1/g.
  for (auto [gm_db, pm_deg] : {std::pair{4.0, 20.0}, {6.0, 30.0}, {10.0, 45.0}, {3.0, 15.0}}) {
    const double g = std::pow(10.0, gm_db / 20), ph = pm_deg * kPi / 180;
    const double s = (1 - 1 / (g * g)) / (2 * (std::cos(ph) - 1 / g));
    const double r = s - 1 / g;
    const CircleCondition c = circle_condition(MarginSpec{gm_db, pm_deg});
    EXPECT_NEAR(c.sigma, s, 1e-12 * s);
    EXPECT_NEAR(c.radius, r, 1e-12 * s);
    // and the points are on it
    EXPECT_NEAR(std::abs(cd(-1 / g, 0) + c.sigma), c.radius, 1e-12);
    EXPECT_NEAR(std::abs(-std::exp(cd(0, ph)) + c.sigma), c.radius, 1e-12);
  }
}

TEST(Margins, CircleDistance) {
  const CircleCondition c = circle_condition(MarginSpec{4.0, 20.0});
  // points on the real axis at known positions relative to the circle
  std::vector<cd> L{{-c.sigma + c.radius + 0.25, 0}, {5.0, 3.0}};
  EXPECT_NEAR(circle_distance(L, c), 0.25, 1e-12);
  L.push_back({-c.sigma, 0.0});  // the centre: distance -r
  EXPECT_NEAR(circle_distance(L, c), -c.radius, 1e-12);
}

TEST(Margins, InvalidInputsThrow) {
  EXPECT_THROW(circle_condition(MarginSpec{1.0, 60.0}), std::invalid_argument);  // g cos(Phi) <= 1
  EXPECT_THROW(circle_condition_from_ratio(0.9, 20.0), std::invalid_argument);
  EXPECT_THROW(circle_condition_from_ratio(2.0, 95.0), std::invalid_argument);
  std::vector<double> f{1.0, 0.5};
  std::vector<cd> L{{1, 0}, {0.5, 0}};
  EXPECT_THROW(loop_margins(f, L), std::invalid_argument);
  f = {1.0, 2.0};
  L = {{1, 0}};
  EXPECT_THROW(loop_margins(f, L), std::invalid_argument);
}
