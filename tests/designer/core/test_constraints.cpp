// Constraint functions (eqs. 14-22) against closed forms, geometry and brute force.
#include <gtest/gtest.h>

#include <random>

#include "designer/core/constraints.h"
#include "test_support.h"

using namespace scantwin;
using namespace scantwin::designer;
namespace ts = scantwin::testing_support;

TEST(Circle, PassesThroughGainAndPhaseMarginPoints) {
  for (double gm_db : {2.0, 4.0, 6.0, 10.0})
    for (double pm_deg : {10.0, 20.0, 30.0, 45.0}) {
      const double g = std::pow(10.0, gm_db / 20.0), phi = pm_deg * M_PI / 180.0;
      if (g * std::cos(phi) <= 1.0) continue;
      const twin::CircleCondition c = twin::circle_condition(twin::MarginSpec{gm_db, pm_deg});
      // The circle's right end on the real axis is the gain-margin point -1/g_m.
      EXPECT_NEAR(-c.sigma + c.radius, -1.0 / g, 1e-12);
      // The phase-margin point on the unit circle, at angle -180 deg + Phi_m, lies on it.
      const std::complex<double> pm_point = -std::polar(1.0, -phi);
      EXPECT_NEAR(std::abs(pm_point + c.sigma), c.radius, 1e-12);
      // A loop with exactly this gain margin touches the circle; one with |L| = 1 at -180 deg + Phi_m too.
      EXPECT_GT(c.sigma, c.radius);  // the circle does not contain the origin
    }
  EXPECT_THROW(twin::circle_condition(twin::MarginSpec{0.0, 20.0}), std::invalid_argument);
  EXPECT_THROW(twin::circle_condition(twin::MarginSpec{1.0, 80.0}), std::invalid_argument);  // g cos(Phi) < 1: no circle
}

TEST(Interaction, PerronRootMatchesPowerIteration) {
  std::mt19937_64 rng(2024);
  std::uniform_real_distribution<double> u(0.0, 0.3);
  for (int trial = 0; trial < 50; ++trial) {
    Mat6c P;
    for (int i = 0; i < 6; ++i)
      for (int j = 0; j < 6; ++j) P(i, j) = std::polar(i == j ? 1.0 + u(rng) : u(rng) * u(rng), 6.0 * u(rng));
    const Mat6 M = twin::interaction_matrix(P);
    for (int i = 0; i < 6; ++i) {
      EXPECT_EQ(M(i, i), 0.0);
      for (int j = 0; j < 6; ++j)
        if (i != j) {
          EXPECT_NEAR(M(i, j), std::abs(P(i, j)) / std::abs(P(j, j)), 1e-15);
        }
    }
    double lo = 0, hi = 0;
    ts::perron_by_power_iteration(M, &lo, &hi);
    const double root = twin::perron_root(M);
    EXPECT_GE(root, lo - 1e-12);
    EXPECT_LE(root, hi + 1e-12);
    EXPECT_NEAR(root, 0.5 * (lo + hi), 1e-10 * std::max(1.0, root));
  }
  // Closed forms: all off-diagonal entries a -> (n - 1) a; nilpotent (strictly upper triangular) -> 0.
  Mat6 J = Mat6::Constant(0.25);
  J.diagonal().setZero();
  EXPECT_NEAR(twin::perron_root(J), 5 * 0.25, 1e-12);
  Mat6 U = Mat6::Zero();
  for (int i = 0; i < 6; ++i)
    for (int j = i + 1; j < 6; ++j) U(i, j) = 1.0 + i + j;
  EXPECT_NEAR(twin::perron_root(U), 0.0, 1e-6);
}

TEST(Crossover, LogLogInterpolationIsExactForAPowerLaw) {
  const auto f = log_frequency_grid_hz(1.0, 500.0, 300);
  std::vector<double> mag(f.size());
  for (std::size_t k = 0; k < f.size(); ++k) mag[k] = std::pow(f[k] / 31.7, -2.0);
  const auto fc = twin::first_gain_crossover_hz(f, mag);
  ASSERT_TRUE(fc.has_value());
  EXPECT_NEAR(*fc, 31.7, 1e-9);
  std::vector<double> small(f.size(), 0.5);
  EXPECT_FALSE(twin::first_gain_crossover_hz(f, small).has_value());
}

namespace {
// A synthetic grid: L0 = K exp(-s tau) / s (integrator + delay), |d| = 1.
DesignGrid delay_integrator_grid(double K, double tau) {
  DesignGrid g;
  g.freq_hz = log_frequency_grid_hz(0.1, 1000.0, 20000);
  g.omega_rad_s = 2.0 * M_PI * 5.0;
  g.sigma = 1.0;
  g.r_m = 0.5;
  for (double f : g.freq_hz) {
    const double w = 2.0 * M_PI * f;
    g.w_rad_s.push_back(w);
    g.L0.push_back(K * std::exp(std::complex<double>(0.0, -w * tau)) / std::complex<double>(0.0, w));
    g.d.push_back(1.0);
    g.lambda.push_back(0.0);
  }
  return g;
}
}  // namespace

TEST(Margins, IntegratorWithDelayClosedForm) {
  const double K = 50.0, tau = 0.004;
  const DesignGrid g = delay_integrator_grid(K, tau);
  const Margins m = loop_margins(g, 0.3, 0.3);  // rho = eta: F = 1
  // Phase crossover at w tau = pi/2: GM = w / K; gain crossover at w = K: PM = 90 deg - K tau.
  ASSERT_TRUE(m.gain_margin_db && m.phase_margin_deg);
  EXPECT_NEAR(*m.gain_margin_db, 20.0 * std::log10(M_PI / (2.0 * tau) / K), 1e-3);
  EXPECT_NEAR(*m.phase_margin_deg, 90.0 - K * tau * 180.0 / M_PI, 1e-3);
  // Distance to the circle centred at -1 with radius 0.5, by brute force.
  double best = INFINITY;
  for (std::size_t k = 0; k < g.size(); ++k) best = std::min(best, std::abs(g.L0[k] + 1.0) - 0.5);
  EXPECT_NEAR(m.min_circle_distance, best, 1e-15);
}

TEST(AlphaLimit, ClosedFormIsTheEdgeOfEq19) {
  const auto& c = ts::public_case();
  Options o;
  const DesignGrid g = make_design_grid(c.plant, c.controller, c.disturbance, 0, ts::kOmegaExpected, o);
  for (auto [rho, eta] : {std::pair{0.01, 0.001}, {0.3, 0.05}, {1.0, 1.0}}) {
    const double a = alpha_limit(g, rho, eta);
    // Brute force: the largest alpha with max_k alpha |d_k| |S_k| <= 1, by bisection on a direct evaluation.
    const double w0 = ts::kOmegaExpected;
    auto holds19 = [&](double alpha) {
      for (std::size_t k = 0; k < c.plant.size(); ++k) {
        const std::complex<double> s(0.0, 2.0 * M_PI * c.plant.freq_hz[k]);
        const auto F = (s * s + 2.0 * rho * w0 * s + w0 * w0) / (s * s + 2.0 * eta * w0 * s + w0 * w0);
        const auto L = c.plant.P[k](0, 0) * c.controller.C[k](0) * F;
        if (alpha * c.disturbance.amplitude[k](0) > std::abs(1.0 + L)) return false;
      }
      return true;
    };
    double lo = 0.0, hi = 10.0;
    for (int i = 0; i < 100; ++i) {
      const double mid = 0.5 * (lo + hi);
      (holds19(mid) ? lo : hi) = mid;
    }
    EXPECT_NEAR(a, lo, 1e-9 * lo);
  }
  // The loop without filter supports alpha_plain of the oracle.
  EXPECT_NEAR(alpha_limit(g, 1.0, 1.0), 0.010749573025482857, 1e-9);
}

TEST(Checker, AgreesWithIndependentEvaluation) {
  const auto& c = ts::public_case();
  Options o;
  const DesignGrid g = make_design_grid(c.plant, c.controller, c.disturbance, 0, ts::kOmegaExpected, o);
  ASSERT_TRUE(g.f_c_hz.has_value());
  EXPECT_NEAR(*g.f_c_hz, 30.0, 0.5);  // oracle README: f_c = 30 Hz
  std::mt19937_64 rng(99);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    const double rho = u(rng), eta = rho * u(rng), alpha = 0.1 * u(rng);
    const ConstraintCheck chk = check_constraints(g, rho, eta, alpha);
    const auto ind = ts::independent_check(c.plant, c.controller, c.disturbance, 0, ts::kOmegaExpected, rho, eta, alpha,
                                           o.margins.gm_db, o.margins.pm_deg, o.beta, 0.5, 2.0);
    EXPECT_NEAR(chk.ws_19.worst, ind.worst19, 1e-9 * std::max(1.0, std::abs(ind.worst19)));
    EXPECT_NEAR(chk.circle_20.worst, ind.worst20, 1e-9 * std::max(1.0, std::abs(ind.worst20)));
    EXPECT_NEAR(chk.gershgorin_21.worst, ind.worst21, 1e-8 * std::max(1.0, std::abs(ind.worst21)));
    EXPECT_NEAR(chk.params_22, ind.worst22, 1e-15);
    EXPECT_EQ(chk.holds(), ind.holds(1e-9));
  }
}
