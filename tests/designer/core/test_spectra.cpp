// Spectra, disturbance estimate (eq. 10), peak search and the eq. 29 prediction.
#include <gtest/gtest.h>

#include <random>

#include "designer/core/disturbance.h"
#include "designer/core/peak.h"
#include "designer/core/prediction.h"
#include "designer/core/design.h"
#include "designer/core/spectra.h"
#include "test_support.h"

using namespace scantwin;
using namespace scantwin::designer;
namespace ts = scantwin::testing_support;

namespace {
RegionRecord sine_region(int id, std::size_t n, double fs, double f0, double A, double phase, int axis, double offset) {
  RegionRecord r;
  r.region = id;
  r.sample_period_s = 1.0 / fs;
  r.error = Eigen::Matrix<double, kNumAxes, Eigen::Dynamic>::Zero(kNumAxes, static_cast<Eigen::Index>(n));
  for (std::size_t i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) / fs;
    r.t_s.push_back(3.0 + t);
    r.error(axis, static_cast<Eigen::Index>(i)) = offset + A * std::sin(2.0 * M_PI * f0 * t + phase);
  }
  return r;
}
}  // namespace

TEST(Spectra, SineOfAmplitudeAReadsA) {
  ScanRecord rec;
  rec.regions.push_back(sine_region(1, 5000, 2000.0, 6.54, 37.0, 0.4, 0, 12.0));
  rec.regions.push_back(sine_region(2, 4200, 2000.0, 6.54, 37.0, 2.1, 0, -3.0));
  const auto s = region_spectra_at(rec, {6.54, 20.0});
  for (const auto& reg : s) {
    EXPECT_NEAR(std::abs(reg[0](0)), 37.0, 37.0 * 2e-3);  // leakage of the -6.54 Hz image only
    EXPECT_LT(std::abs(reg[1](0)), 37.0 * 1e-3);          // far from the line: Hann sidelobes
    EXPECT_LT(std::abs(reg[0](1)), 1e-12);                // the other axes are zero
  }
  const auto avg = average_amplitude(s);
  EXPECT_NEAR(avg[0](0), 0.5 * (std::abs(s[0][0](0)) + std::abs(s[1][0](0))), 1e-12);
}

TEST(Spectra, FftwBinsMatchTheDirectDtft) {
  std::mt19937_64 rng(5);
  std::normal_distribution<double> n(0.0, 1.0);
  RegionRecord r = sine_region(1, 1500, 2000.0, 7.5, 3.0, 0.0, 2, 0.0);
  for (Eigen::Index i = 0; i < r.error.cols(); ++i)
    for (int a = 0; a < kNumAxes; ++a) r.error(a, i) += n(rng);
  FftSpectrumAnalyzer fa;
  const BinSpectrum b = fa.region_spectrum(r);
  const BinSpectrum b2 = fa.region_spectrum(r);  // plan reuse gives the same numbers
  ASSERT_EQ(b.freq_hz.size(), 751u);
  ScanRecord rec;
  rec.regions.push_back(r);
  const std::vector<double> bins = {b.freq_hz[1], b.freq_hz[5], b.freq_hz[100], b.freq_hz[750]};
  const auto d = region_spectra_at(rec, bins);
  for (std::size_t j = 0; j < bins.size(); ++j) {
    const std::size_t k = j == 0 ? 1 : j == 1 ? 5 : j == 2 ? 100 : 750;
    for (int a = 0; a < kNumAxes; ++a) {
      EXPECT_NEAR(b.amplitude[k](a), std::abs(d[0][j](a)), 1e-9 * (1.0 + b.amplitude[k](a)));
      EXPECT_EQ(b.amplitude[k](a), b2.amplitude[k](a));
    }
  }
}

TEST(Disturbance, MatchesTheOracleDisturbanceFile) {
  const auto& c = ts::public_case();
  const DisturbanceSpectrum d = estimate_disturbance(c.plant, c.controller, c.errors);
  ASSERT_EQ(d.size(), c.disturbance.size());
  double worst = 0.0;
  for (std::size_t k = 0; k < d.size(); ++k)
    for (int a = 0; a < kNumAxes; ++a) {
      const double ref = c.disturbance.amplitude[k](a);
      worst = std::max(worst, std::abs(d.amplitude[k](a) - ref) / std::max(ref, 1e-300));
    }
  EXPECT_LT(worst, 1e-6);  // the oracle's estimator is the one described in spectra.h / disturbance.h
}

TEST(Peak, ParabolaVertexAndPublicCase) {
  // y = -(x - 0.3)^2 + 2 through x = 0, 0.5, 1.
  auto y = [](double x) { return -(x - 0.3) * (x - 0.3) + 2.0; };
  EXPECT_NEAR(parabola_vertex(0.0, y(0.0), 0.5, y(0.5), 1.0, y(1.0)), 0.3, 1e-14);
  const auto& c = ts::public_case();
  const auto avg = average_amplitude(region_spectra_at(c.errors, c.plant.freq_hz));
  const PeakEstimate p = find_peak(c.plant.freq_hz, avg, 0);
  EXPECT_TRUE(p.refined);
  EXPECT_NEAR(p.omega_rad_s, ts::kOmegaExpected, 1e-6 * ts::kOmegaExpected);
  // A band excluding the peak finds another point inside the band.
  const PeakEstimate q = find_peak(c.plant.freq_hz, avg, 0, std::array<double, 2>{20.0, 100.0});
  EXPECT_GE(q.f_hz, 20.0);
  EXPECT_LE(q.f_hz, 100.0);
  EXPECT_THROW(find_peak(c.plant.freq_hz, avg, 0, std::array<double, 2>{600.0, 700.0}), std::invalid_argument);
}

TEST(Eq29, FilterOneGivesBackTheErrors) {
  const auto& c = ts::public_case();
  Eq29Predictor pred(c.plant, c.controller);
  const ScanRecord out = pred.predict(c.errors, 0, {ts::kOmegaExpected, 0.3, 0.3});  // rho = eta: F = 1
  for (std::size_t r = 0; r < out.regions.size(); ++r) {
    const double scale = c.errors.regions[r].error.cwiseAbs().maxCoeff();
    EXPECT_LT((out.regions[r].error - c.errors.regions[r].error).cwiseAbs().maxCoeff(), 1e-10 * scale);
  }
  const Vec6 rms = pooled_rms(c.errors);
  EXPECT_NEAR(rms(0), ts::kRmsWithout, 1e-9 * ts::kRmsWithout);
}

TEST(Eq29, MatchesANaiveDftImplementation) {
  // Constant P and C on a grid covering bins 1..N/2 (N odd: no Nyquist bin), DC outside the grid.
  const std::size_t N = 63;
  const double fs = 1000.0, omega = 2.0 * M_PI * 60.0, rho = 0.4, eta = 0.05;
  PlantFrf P;
  ControllerFrf C;
  std::mt19937_64 rng(11);
  std::normal_distribution<double> n(0.0, 1.0);
  Mat6c P0;
  Vec6c C0;
  for (int i = 0; i < 6; ++i) {
    C0(i) = cdouble(1.0 + 0.1 * n(rng), 0.1 * n(rng));
    for (int j = 0; j < 6; ++j) P0(i, j) = (i == j ? 2.0 : 0.1) * cdouble(n(rng), n(rng));
  }
  for (double f : log_frequency_grid_hz(10.0, 600.0, 40)) {
    P.freq_hz.push_back(f);
    C.freq_hz.push_back(f);
    P.P.push_back(P0);
    C.C.push_back(C0);
  }
  ScanRecord rec;
  RegionRecord r;
  r.region = 1;
  r.sample_period_s = 1.0 / fs;
  r.error.resize(6, N);
  for (std::size_t i = 0; i < N; ++i) {
    r.t_s.push_back(i / fs);
    for (int a = 0; a < 6; ++a) r.error(a, static_cast<Eigen::Index>(i)) = n(rng);
  }
  rec.regions.push_back(r);
  Eq29Predictor pred(P, C);
  const ScanRecord out = pred.predict(rec, 2, {omega, rho, eta});

  using cd = std::complex<double>;
  std::vector<Vec6c> X(N);
  for (std::size_t b = 0; b < N; ++b) {
    X[b].setZero();
    for (std::size_t i = 0; i < N; ++i)
      X[b] += std::polar(1.0, -2.0 * M_PI * double(b * i) / double(N)) * r.error.col(static_cast<Eigen::Index>(i)).cast<cd>();
  }
  for (std::size_t b = 1; b <= N / 2; ++b) {
    const double w = 2.0 * M_PI * b * fs / N;
    const cd s(0.0, w);
    Mat6c F = Mat6c::Identity();
    F(2, 2) = (s * s + 2.0 * rho * omega * s + omega * omega) / (s * s + 2.0 * eta * omega * s + omega * omega);
    const Mat6c PC = P0 * C0.asDiagonal();
    X[b] = (Mat6c::Identity() + PC * F).inverse() * (Mat6c::Identity() + PC) * X[b];
    X[N - b] = X[b].conjugate();  // the real-signal convention of the c2r transform
  }
  for (std::size_t i = 0; i < N; ++i) {
    Vec6c x = Vec6c::Zero();
    for (std::size_t b = 0; b < N; ++b) x += std::polar(1.0, 2.0 * M_PI * double(b * i) / double(N)) * X[b];
    x /= double(N);
    for (int a = 0; a < 6; ++a) EXPECT_NEAR(out.regions[0].error(a, static_cast<Eigen::Index>(i)), x(a).real(), 1e-10);
  }
}

TEST(Peak, FftBinCrossCheckFindsTheLineBin) {
  ScanRecord rec;
  // 4000 samples at 2 kHz: bins every 0.5 Hz; a line at 7.5 Hz (a bin) and a weaker one at 20 Hz.
  RegionRecord r = sine_region(1, 4000, 2000.0, 7.5, 10.0, 0.2, 1, 5.0);
  for (Eigen::Index i = 0; i < r.error.cols(); ++i) r.error(1, i) += 4.0 * std::sin(2.0 * M_PI * 20.0 * i / 2000.0);
  rec.regions.push_back(r);
  const auto peaks = region_bin_peaks_hz(rec, 1, std::nullopt);
  ASSERT_EQ(peaks.size(), 1u);
  EXPECT_DOUBLE_EQ(peaks[0], 7.5);
  EXPECT_DOUBLE_EQ(region_bin_peaks_hz(rec, 1, std::array<double, 2>{15.0, 30.0})[0], 20.0);
}

// region_spectra_at at many frequencies (its fast path, a non-uniform FFT) against the defining sum
// evaluated term by term with std::polar (brute force), on noise plus lines, odd and even lengths,
// frequencies from near 0 to beyond Nyquist.
TEST(Spectra, ManyFrequenciesMatchTheBruteForceDtft) {
  for (const Eigen::Index n : {Eigen::Index{3001}, Eigen::Index{4096}}) {
    std::mt19937_64 rng(11 + n);
    std::normal_distribution<double> noise(0.0, 1.0);
    RegionRecord r = sine_region(1, static_cast<std::size_t>(n), 2000.0, 7.5, 3.0, 0.0, 2, 0.0);
    for (Eigen::Index i = 0; i < n; ++i)
      for (int a = 0; a < kNumAxes; ++a) r.error(a, i) += 0.5 * noise(rng) + 0.01 * a * static_cast<double>(i % 17);
    ScanRecord rec;
    rec.regions.push_back(r);
    std::vector<double> f;
    for (int k = 0; k < 300; ++k) f.push_back(0.05 * std::pow(10.0, 4.7 * k / 299.0));  // 0.05 Hz .. 2.5 kHz
    const auto fast = region_spectra_at(rec, f);
    // Brute force: mean-removed, Hann-windowed, 2 / sum(w) scaled (spectra.h).
    const auto w = hann_window(static_cast<std::size_t>(n));
    double wsum = 0.0;
    for (double v : w) wsum += v;
    const Vec6 mean = r.error.rowwise().mean();
    double worst = 0.0, largest = 0.0;
    for (std::size_t k = 0; k < f.size(); ++k) {
      Vec6c acc = Vec6c::Zero();
      for (Eigen::Index i = 0; i < n; ++i) {
        const cdouble p = std::polar(1.0, -2.0 * M_PI * f[k] * r.sample_period_s * static_cast<double>(i));
        for (int a = 0; a < kNumAxes; ++a) acc(a) += p * (w[static_cast<std::size_t>(i)] * (r.error(a, i) - mean(a)));
      }
      for (int a = 0; a < kNumAxes; ++a) {
        const cdouble ref = 2.0 / wsum * acc(a);
        worst = std::max(worst, std::abs(fast[0][k](a) - ref));
        largest = std::max(largest, std::abs(ref));
      }
    }
    std::printf("n = %ld: largest |E| %.3f, worst |fast - brute force| %.2e\n", static_cast<long>(n), largest, worst);
    EXPECT_LT(worst, 1e-9 * largest) << "n = " << n;
  }
}

// check_between_points (peak.h): two lines, 6.54 Hz (amplitude 10) and 7.5 Hz (7), on an FRF grid that has
// a point at 7.5 Hz but none within 0.2 Hz of 6.54 Hz: the grid's largest value is the 7.5 Hz line, the
// check finds the 6.54 Hz line between the points (exact DTFT), with its amplitude.
TEST(PeakBetweenPoints, FindsTheLineACoarseGridStepsOver) {
  ScanRecord rec;
  RegionRecord r = sine_region(1, 6000, 2000.0, 6.54, 10.0, 0.3, 0, 0.0);
  const RegionRecord r2 = sine_region(1, 6000, 2000.0, 7.5, 7.0, 1.1, 0, 0.0);
  r.error.row(0) += r2.error.row(0);
  rec.regions.push_back(r);
  const std::vector<double> grid = {5.0, 5.6, 6.3, 6.8, 7.1, 7.5, 7.9, 8.6, 9.5};
  const std::vector<Vec6> amp = average_amplitude(region_spectra_at(rec, grid));
  const PeakEstimate p = find_peak(grid, amp, 0);
  EXPECT_NEAR(p.f_hz, 7.5, 0.1);  // the grid's view
  const BetweenPointsCheck b = check_between_points(rec, grid, amp, 0, std::nullopt, 5, 16);
  EXPECT_NEAR(b.f_hz, 6.54, 0.04);
  EXPECT_NEAR(b.amplitude, 10.0, 0.6);  // a sub point within 0.03 Hz of the line: Hann main lobe ~0.67 Hz
  EXPECT_GT(b.amplitude, kBetweenPointsFactor * p.amplitude);
  // Band limits: restricted to 7-10 Hz, the 6.54 Hz line is out of reach.
  const std::array<double, 2> band = {7.0, 10.0};
  const BetweenPointsCheck nb = check_between_points(rec, grid, amp, 0, band, 5, 16);
  EXPECT_GE(nb.f_hz, 7.0);
  EXPECT_LT(nb.amplitude, 8.0);
}

// a region of 2 samples has an all-zero Hann window: 2 / sum(w) = inf, every spectrum NaN,
// and the peak search took the first grid point (exit 0). The spectra now refuse it, and any value that
// is not finite, naming the region.
TEST(Spectra, NeverReturnNaNSilently) {
  ScanRecord rec;
  rec.regions.push_back(sine_region(3, 2, 1000.0, 10.0, 1.0, 0.3, 0, 0.0));
  try {
    region_spectra_at(rec, {5.0, 10.0});
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("region 3: 2 samples give a Hann window of zero sum"), std::string::npos)
        << e.what();
  }
  FftSpectrumAnalyzer fft;
  EXPECT_THROW(fft.region_spectrum(rec.regions[0]), std::invalid_argument);
  rec.regions[0] = sine_region(4, 64, 1000.0, 10.0, 1.0, 0.3, 0, 0.0);
  for (int i = 5; i < 8; ++i) rec.regions[0].error(1, i) = 1.7e308;  // their sum (the mean) overflows
  EXPECT_THROW(region_spectra_at(rec, {5.0, 10.0}), std::invalid_argument);
}

// The one-axis evaluations the peak checks use (only their axis is read): the FFT bins and the direct
// sum bit for bit that axis of the six-axis evaluation, the other axes 0; the one-axis NUFFT against
// the brute-force sum as the six-axis one is, and within rounding of it.
TEST(Spectra, OneAxisEvaluationsAreThatAxisOfTheSixAxisOnes) {
  std::mt19937_64 rng(23);
  std::normal_distribution<double> noise(0.0, 1.0);
  ScanRecord rec;
  for (int id = 1; id <= 2; ++id) {
    RegionRecord r = sine_region(id, 3001 + 500 * static_cast<std::size_t>(id), 2000.0, 6.5, 2.0, 0.3 * id, 3, 0.0);
    for (Eigen::Index i = 0; i < r.error.cols(); ++i)
      for (int a = 0; a < kNumAxes; ++a) r.error(a, i) += noise(rng) + 0.02 * a;
    rec.regions.push_back(r);
  }
  FftSpectrumAnalyzer fa;
  for (int axis : {0, 3, 5}) {
    const BinSpectrum all = fa.region_spectrum(rec.regions[0]);
    const BinSpectrum one = fa.region_spectrum(rec.regions[0], axis);
    ASSERT_EQ(all.freq_hz, one.freq_hz);
    for (std::size_t k = 0; k < all.amplitude.size(); ++k)
      for (int a = 0; a < kNumAxes; ++a) ASSERT_EQ(one.amplitude[k](a), a == axis ? all.amplitude[k](a) : 0.0);
    const std::vector<double> few = {5.9, 6.47, 6.5, 6.53, 7.5, 40.0};  // < 64: the direct sum
    const std::vector<Vec6> full = average_amplitude(region_spectra_at(rec, few));
    const std::vector<Vec6> only = average_amplitude_at(rec, few, axis);
    for (std::size_t k = 0; k < few.size(); ++k)
      for (int a = 0; a < kNumAxes; ++a) ASSERT_EQ(only[k](a), a == axis ? full[k](a) : 0.0);
    std::vector<double> many;  // >= 64: the NUFFT
    for (int k = 0; k < 80; ++k) many.push_back(1.0 + 0.25 * k);
    const std::vector<Vec6> full_m = average_amplitude(region_spectra_at(rec, many));
    const std::vector<Vec6> only_m = average_amplitude_at(rec, many, axis);
    double largest = 0.0;
    for (const Vec6& v : full_m) largest = std::max(largest, v(axis));
    for (std::size_t k = 0; k < many.size(); ++k) {
      EXPECT_NEAR(only_m[k](axis), full_m[k](axis), 1e-12 * largest) << many[k] << " Hz";
      for (int a = 0; a < kNumAxes; ++a)
        if (a != axis) ASSERT_EQ(only_m[k](a), 0.0);
    }
    // The brute-force sum at a few of them (the defining formula, spectra.h).
    for (std::size_t k : {std::size_t{0}, std::size_t{22}, std::size_t{79}}) {
      double avg = 0.0;
      for (const RegionRecord& r : rec.regions) {
        const std::size_t n = static_cast<std::size_t>(r.error.cols());
        const auto w = hann_window(n);
        double wsum = 0.0, mean = 0.0;
        for (std::size_t i = 0; i < n; ++i) {
          wsum += w[i];
          mean += r.error(axis, static_cast<Eigen::Index>(i)) / static_cast<double>(n);
        }
        cdouble acc = 0.0;
        for (std::size_t i = 0; i < n; ++i)
          acc += std::polar(1.0, -2.0 * M_PI * many[k] * r.sample_period_s * static_cast<double>(i)) *
                 (w[i] * (r.error(axis, static_cast<Eigen::Index>(i)) - mean));
        avg += std::abs(2.0 / wsum * acc) / static_cast<double>(rec.regions.size());
      }
      EXPECT_NEAR(only_m[k](axis), avg, 1e-9 * largest) << many[k] << " Hz";
    }
  }
  EXPECT_THROW(average_amplitude_at(rec, {1.0}, 6), std::invalid_argument);
  EXPECT_THROW(fa.region_spectrum(rec.regions[0], 6), std::invalid_argument);
}
