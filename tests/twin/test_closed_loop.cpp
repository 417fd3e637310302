// Closed-loop scan simulation (twin/closed_loop.h): structured plant vs the exact discrete model,
// structured loop vs the dense closed loop, decimation filter, cogging line, reproducibility, and
// the default scenario's per-region spectrum (paper Fig. 17 picture).
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <random>

#include "tests/twin/hann_dtft.h"
#include "tests/twin/loop_reference.h"
#include "twin/closed_loop.h"
#include "twin/scenario.h"

using namespace scantwin;
using namespace scantwin::twin;

namespace {
constexpr double kPi = 3.14159265358979323846;

// Hann-windowed DTFT amplitude of a record, mean removed (a sine of amplitude A reads A).
double hann_amplitude(const Eigen::VectorXd& x_in, double fs, double f) {
  const Eigen::VectorXd x = x_in.array() - x_in.mean();
  return scantwin::test::hann_dtft_amplitude(x, static_cast<std::size_t>(x.size()), fs, f);
}
double peak_frequency(const Eigen::VectorXd& x, double fs, double lo, double hi, double df) {
  double best = -1, bf = 0;
  for (double f = lo; f <= hi; f += df) {
    const double a = hann_amplitude(x, fs, f);
    if (a > best) {
      best = a;
      bf = f;
    }
  }
  return bf;
}
Scenario quiet_scenario() {
  Scenario s = default_scenario();
  auto& d = s.disturbances;
  d.cogging.amplitude_N = 0;
  d.gravity_canceller.band_force_rms_N = 0;
  d.gravity_canceller.mode_force_amplitude_N = 0;
  d.ground.broadband_force_rms_N = 0;
  for (auto& m : d.ground.floor_modes) m.force_rms_N = 0;
  d.sensor.noise_rms_count.setZero();
  d.sensor.quantize = false;
  return s;
}
}  // namespace

TEST(StructuredPlant, MatchesExactDiscreteStateSpace) {
  const Scenario s = default_scenario();
  const StagePlant plant(s.plant);
  const DiscreteStateSpace d = plant.discrete(s.control_period_s());
  StructuredPlant sp(plant, s.control_period_s());
  const test::MaxDeviation m = test::compare_with_discrete(sp, d, 3, 3000, [](int) {});
  EXPECT_GT(m.max_ref, 1.0);
  EXPECT_LT(m.max_err, 1e-9 * m.max_ref);
}

TEST(ClosedLoop, StructuredLoopEqualsDenseClosedLoop) {
  const Scenario s = quiet_scenario();
  const DenseClosedLoop cl = dense_closed_loop(s);
  ClosedLoop loop(s);
  std::mt19937_64 rng(9);
  std::normal_distribution<double> n(0.0, 1.0);
  const test::MaxDeviation m = test::compare_with_dense(loop, cl, 20000, [&](int k, Vec6& r, Vec6& f) {
    r[0] = 100.0 * std::sin(2 * kPi * 7.0 * k * 1e-4);
    for (int i = 0; i < 6; ++i) f[i] = n(rng);
  });
  EXPECT_GT(m.max_ref, 10.0);
  EXPECT_LT(m.max_err, 1e-7 * m.max_ref);
  // The dense closed loop is stable (the controller stabilizes the plant).
  EXPECT_LT(spectral_radius(cl.A), 1.0);
}

TEST(ClosedLoop, WithPeakFilterEqualsDenseClosedLoop) {
  const Scenario s = quiet_scenario();
  const std::vector<PeakFilterSetting> pf = {{0, 0, {41.1, 0.3, 0.03}}};
  const DenseClosedLoop cl = dense_closed_loop(s, pf);
  ClosedLoop loop(s, pf);
  const test::MaxDeviation m = test::compare_with_dense(
      loop, cl, 20000, [](int k, Vec6&, Vec6& f) { f[0] = std::sin(2 * kPi * 6.54 * k * 1e-4); });
  EXPECT_GT(m.max_ref, 1.0);
  EXPECT_LT(m.max_err, 1e-7 * m.max_ref);
  EXPECT_LT(spectral_radius(cl.A), 1.0);
}

// A peak filter at the cogging line reduces it by the factor the frequency responses predict:
// |S_with / S_without| = |1 + L| / |1 + L F| at 6.54 Hz (x loop, SISO approximation of the
// nearly decoupled plant; the 6x6 version with the discrete FRFs is used here).
TEST(ClosedLoop, PeakFilterReducesCoggingLineAsPredicted) {
  Scenario s = quiet_scenario();
  s.disturbances.cogging.amplitude_N = 0.5;
  s.scan.regions = 1;
  s.scan.region_duration_s = 6.0;
  const double f0 = s.scan.velocity_m_s / s.disturbances.cogging.pitch_m;
  const PeakFilter p{2 * kPi * f0, 0.3, 0.03};
  ScanSimOptions with;
  with.peak_filters = {{0, 0, p}};
  const ScanResult a = simulate_scan(s), b = simulate_scan(s, with);
  const double fs = s.record_rate_hz;
  const double amp_a = hann_amplitude(a.errors.regions[0].error.row(0).transpose(), fs, f0);
  const double amp_b = hann_amplitude(b.errors.regions[0].error.row(0).transpose(), fs, f0);
  // prediction: e = (I + P C F)^-1 P d with d along the cogging coupling
  const DiscreteStateSpace Pd = StagePlant(s.plant).discrete(s.control_period_s());
  const Mat6c P = frequency_response(Pd, 2 * kPi * f0);
  const Vec6c C = DiagonalController(s.controller).discrete_frf(f0);
  Vec6c F = Vec6c::Ones();
  F[0] = peak_filter_section_frf(p, s.control_period_s(), 2 * kPi * f0);
  const Vec6c d = s.disturbances.cogging.coupling.cast<cdouble>();
  const Mat6c I = Mat6c::Identity();
  const Vec6c e_without = (I + P * C.asDiagonal()).fullPivLu().solve(P * d);
  const Vec6c e_with = (I + P * C.asDiagonal() * F.asDiagonal()).fullPivLu().solve(P * d);
  const double predicted = std::abs(e_with[0]) / std::abs(e_without[0]);
  EXPECT_LT(predicted, 0.3);
  EXPECT_NEAR(amp_b / amp_a, predicted, 0.1 * predicted);
  EXPECT_NEAR(amp_a, 0.5 * std::abs(e_without[0]), 0.05 * amp_a);  // absolute level of the line
}

TEST(DecimationFilter, UnityDcFlatPassbandDeepStopband) {
  const std::vector<double> h = decimation_filter(5);
  auto mag = [&](double f_over_fs) {
    std::complex<double> a = 0;
    for (std::size_t i = 0; i < h.size(); ++i) a += h[i] * std::exp(std::complex<double>(0, -2 * kPi * f_over_fs * i));
    return std::abs(a);
  };
  EXPECT_NEAR(mag(0.0), 1.0, 1e-12);
  // record rate = fs / 5: pass band to 0.25 fr = 0.05 fs, stop band from 0.5 fr = 0.1 fs
  for (double f = 0.0; f <= 0.05; f += 0.005) EXPECT_NEAR(mag(f), 1.0, 0.012) << f;
  for (double f = 0.1; f <= 0.5; f += 0.003) EXPECT_LT(mag(f), 2.2e-4) << f;  // Blackman: -73 dB
}

TEST(ScanSimulation, SameSeedSameRecordDifferentSeedDifferent) {
  Scenario s = default_scenario();
  s.scan.region_duration_s = 1.0;
  s.scan.regions = 2;
  const ScanResult a = simulate_scan(s), b = simulate_scan(s);
  s.seed += 1;
  const ScanResult c = simulate_scan(s);
  ASSERT_EQ(a.errors.regions.size(), 2u);
  for (std::size_t r = 0; r < 2; ++r) EXPECT_EQ(a.errors.regions[r].error, b.errors.regions[r].error);
  EXPECT_NE(a.errors.regions[0].error, c.errors.regions[0].error);
}

// ScanBuffers (kept by stage_sim across scans) hold the full-rate records only: a reused buffer,
// last filled by a longer scan with the control record, gives the records of a fresh one, bit for bit.
TEST(ScanSimulation, ReusedFullRateBuffersGiveTheRecordsOfFreshOnes) {
  Scenario longer = default_scenario();
  longer.scan.region_duration_s = 1.5;
  longer.scan.regions = 2;
  Scenario s = longer;
  s.scan.region_duration_s = 1.0;
  s.seed += 3;
  ScanBuffers kept;
  ScanSimOptions with_control;
  with_control.buffers = &kept;
  (void)simulate_scan(longer, with_control);
  for (const bool control : {false, true}) {
    ScanSimOptions fresh, reused;
    fresh.record_control = reused.record_control = control;
    reused.buffers = &kept;
    const ScanResult a = simulate_scan(s, fresh), b = simulate_scan(s, reused);
    ASSERT_EQ(a.errors.regions.size(), b.errors.regions.size());
    for (std::size_t r = 0; r < a.errors.regions.size(); ++r) {
      EXPECT_EQ(a.errors.regions[r].t_s, b.errors.regions[r].t_s);
      EXPECT_EQ(a.errors.regions[r].error, b.errors.regions[r].error) << "region " << r + 1;
    }
    ASSERT_EQ(a.control.size(), control ? 2u : 0u);
    ASSERT_EQ(b.control.size(), a.control.size());
    for (std::size_t r = 0; r < a.control.size(); ++r) EXPECT_EQ(a.control[r], b.control[r]) << "region " << r + 1;
    EXPECT_EQ(kept.error.cols(), b.steps);  // resized to this scan, not left at the longer one
  }
}

TEST(ScanSimulation, RegionsHaveTheRecordRateAndDuration) {
  Scenario s = default_scenario();
  s.scan.region_duration_s = 1.5;
  const ScanResult r = simulate_scan(s);
  ASSERT_EQ(static_cast<int>(r.errors.regions.size()), s.scan.regions);
  for (const auto& rr : r.errors.regions) {
    EXPECT_DOUBLE_EQ(rr.sample_period_s, 1.0 / s.record_rate_hz);
    EXPECT_NEAR(rr.samples() * rr.sample_period_s, 1.5, 2.0 / s.record_rate_hz);
    for (std::size_t i = 1; i < rr.samples(); ++i) EXPECT_NEAR(rr.t_s[i] - rr.t_s[i - 1], rr.sample_period_s, 1e-9);
  }
}

TEST(ScanSimulation, CoggingLineMovesWithScanVelocity) {
  for (double v : {0.1, 0.08}) {
    Scenario s = quiet_scenario();
    s.disturbances.cogging.amplitude_N = 0.5;
    s.scan.velocity_m_s = v;
    s.scan.regions = 1;
    s.scan.region_duration_s = 6.0;
    const ScanResult r = simulate_scan(s);
    const auto& rr = r.errors.regions.at(0);
    const Eigen::VectorXd x = rr.error.row(0).transpose();
    const double c = peak_frequency(x, s.record_rate_hz, 3.0, 12.0, 0.05);
    const double f = peak_frequency(x, s.record_rate_hz, c - 0.06, c + 0.06, 0.002);
    EXPECT_NEAR(f, v / s.disturbances.cogging.pitch_m, 0.05) << "v = " << v;
  }
}

// The default scenario reproduces the paper's picture (full 12 s regions).
TEST(DefaultScenario, PerRegionPeaksAndBandDominance) {
  const Scenario s = default_scenario();
  const ScanResult r = simulate_scan(s);
  ASSERT_EQ(r.errors.regions.size(), 4u);
  for (const auto& rr : r.errors.regions) {
    const Eigen::VectorXd x = rr.error.row(0).transpose();
    const double fs = 1.0 / rr.sample_period_s;
    const double coarse = peak_frequency(x, fs, 1.0, 60.0, 0.05);  // global maximum, then refined
    const double f = peak_frequency(x, fs, coarse - 0.06, coarse + 0.06, 0.002);
    const double expected = (rr.region == 2 || rr.region == 3) ? 7.5 : 6.54;
    EXPECT_NEAR(f, expected, 0.15) << "region " << rr.region;
    // 5-10 Hz band share of the variance: brute-force DFT power over the bins (mean removed)
    const Eigen::Index n = x.size();
    const Eigen::VectorXd xm = x.array() - x.mean();
    double band = 0;
    for (Eigen::Index k = static_cast<Eigen::Index>(std::ceil(5.0 * n / fs)); k <= static_cast<Eigen::Index>(10.0 * n / fs); ++k) {
      std::complex<double> a = 0;
      for (Eigen::Index i = 0; i < n; ++i)
        a += xm[i] * std::exp(std::complex<double>(0, -2 * kPi * double((k * i) % n) / n));
      band += 2 * std::norm(a) / (double(n) * n);
    }
    const double var = xm.squaredNorm() / n;
    EXPECT_GT(band / var, 0.6) << "region " << rr.region;
  }
  EXPECT_GT(r.rms_count[0], 10.0);
  EXPECT_LT(r.rms_count[0], 150.0);
}
