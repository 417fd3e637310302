// FRF identification (twin/identification.h): sign/conjugation convention on synthetic data with a
// known answer, and the closed-loop experiment on the twin against the analytic discrete FRF.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>

#include "twin/identification.h"
#include "twin/scenario.h"

using namespace scantwin;
using namespace scantwin::twin;

namespace {
constexpr double kPi = 3.14159265358979323846;
}

// y_i[n] = sum_j g_ij u_j[n - d_ij] (circular delays of periodic signals) has the exact FRF
// P_ij = g_ij e^{-j 2 pi f d_ij / fs} (e^{+j w t} convention: a delay is a phase LAG).
TEST(Identification, SignConventionDelayIsPhaseLag) {
  const int n = 1000, M = 3;
  const double fs = 1000.0;
  const std::vector<int> bins = {3, 10, 57, 123, 301};
  Eigen::Matrix<double, 6, 6> g;
  Eigen::Matrix<int, 6, 6> d;
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j) {
      g(i, j) = (i == j) ? 2.0 + i : 0.1 * (1 + i + 2 * j);
      d(i, j) = (i + 3 * j) % 7 + 1;
    }
  std::mt19937_64 rng(1);
  std::vector<Eigen::MatrixXd> U(6), Y(6);
  for (int j = 0; j < 6; ++j) {
    const std::vector<double> e = multisine_period(bins, n, 1.0, rng);
    U[j] = Eigen::MatrixXd::Zero(6, M * n);
    // a little feedback-like mixing into the other inputs keeps U full rank but not diagonal
    for (int c = 0; c < M * n; ++c)
      for (int i = 0; i < 6; ++i) U[j](i, c) = (i == j ? 1.0 : 0.05 * (i + 1)) * e[c % n];
    Y[j] = Eigen::MatrixXd::Zero(6, M * n);
    for (int c = 0; c < M * n; ++c)
      for (int i = 0; i < 6; ++i)
        for (int jj = 0; jj < 6; ++jj) Y[j](i, c) += g(i, jj) * U[j](jj, ((c - d(i, jj)) % n + n) % n);
  }
  const LineFrf est = estimate_frf_on_lines(U, Y, n, fs, bins);
  ASSERT_EQ(est.freq_hz.size(), bins.size());
  for (std::size_t b = 0; b < bins.size(); ++b) {
    const double f = bins[b] * fs / n;
    EXPECT_NEAR(est.freq_hz[b], f, 1e-12);
    for (int i = 0; i < 6; ++i)
      for (int j = 0; j < 6; ++j) {
        const std::complex<double> expect = std::polar(g(i, j), -2 * kPi * f * d(i, j) / fs);
        EXPECT_LT(std::abs(est.P[b](i, j) - expect), 1e-9 * g(i, j)) << i << "," << j << " at " << f;
        EXPECT_GT(est.coherence[b](i, j), 0.999999);
      }
  }
}

TEST(Identification, MultisineHasRequestedRmsAndLines) {
  std::mt19937_64 rng(4);
  const std::vector<int> bins = {5, 6, 7, 40};
  const std::vector<double> x = multisine_period(bins, 400, 3.0, rng);
  double s2 = 0;
  for (double v : x) s2 += v * v;
  EXPECT_NEAR(std::sqrt(s2 / x.size()), 3.0, 1e-9);
  const std::vector<int> b = multisine_bins(log_frequency_grid_hz(1.0, 500.0, 1000), 5.0);
  EXPECT_EQ(b.front(), 5);     // 1 Hz
  EXPECT_EQ(b.back(), 2500);   // 500 Hz
  for (std::size_t i = 1; i < b.size(); ++i) EXPECT_GT(b[i], b[i - 1]);
}

// The closed-loop experiment on the default twin recovers the analytic FRF of the discretized
// plant within 1 dB / 5 deg where the coherence is high (diagonal terms).
TEST(Identification, ClosedLoopExperimentMatchesAnalyticFrf) {
  const Scenario s = default_scenario();
  const IdentificationResult id = identify_plant(s);
  const PlantFrf truth = analytic_discrete_frf(s, id.measured.freq_hz);
  ASSERT_EQ(id.measured.size(), 1000u);
  int checked = 0, within = 0, high = 0;
  double worst_db = 0, worst_deg = 0;
  for (std::size_t k = 0; k < id.measured.size(); ++k)
    for (int a = 0; a < 6; ++a) {
      if (id.measured.coherence[k](a, a) < 0.95) continue;
      ++high;
      const std::complex<double> m = id.measured.P[k](a, a), t = truth.P[k](a, a);
      const double db = std::abs(20 * std::log10(std::abs(m) / std::abs(t)));
      const double deg = std::abs(std::arg(m / t)) * 180 / kPi;
      ++checked;
      if (db <= 1.0 && deg <= 5.0) ++within;
      worst_db = std::max(worst_db, db);
      worst_deg = std::max(worst_deg, deg);
    }
  // high coherence over (almost) all of the grid, and there the estimate is within 1 dB / 5 deg
  EXPECT_GE(high, static_cast<int>(0.95 * 6 * 1000));
  EXPECT_EQ(within, checked) << "worst " << worst_db << " dB, " << worst_deg << " deg";
}
