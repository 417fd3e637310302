// Disturbance sources (twin/disturbances.h) against closed forms and independent DFTs.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <vector>

#include "tests/twin/hann_dtft.h"
#include "twin/disturbances.h"

using namespace scantwin;
using namespace scantwin::twin;

namespace {
constexpr double kPi = 3.14159265358979323846;

DisturbanceParams silent() {
  DisturbanceParams d;
  d.cogging.amplitude_N = 0.0;
  d.gravity_canceller.band_force_rms_N = 0.0;
  d.gravity_canceller.mode_force_amplitude_N = 0.0;
  d.ground.broadband_force_rms_N = 0.0;
  for (auto& m : d.ground.floor_modes) m.force_rms_N = 0.0;
  return d;
}

// Hann-windowed DTFT amplitude (a sine of amplitude A reads A), maximum over [f_lo, f_hi].
double hann_amp(const std::vector<double>& x, double fs, double f) {
  return scantwin::test::hann_dtft_amplitude(x, x.size(), fs, f);
}
std::pair<double, double> peak(const std::vector<double>& x, double fs, double f_lo, double f_hi, double df) {
  double best = 0, bf = 0;
  for (double f = f_lo; f <= f_hi; f += 10 * df) {  // coarse
    const double a = hann_amp(x, fs, f);
    if (a > best) best = a, bf = f;
  }
  const double c = bf;
  for (double f = c - 10 * df; f <= c + 10 * df; f += df) {  // fine
    const double a = hann_amp(x, fs, f);
    if (a >= best) best = a, bf = f;
  }
  return {bf, best};
}
}  // namespace

TEST(Cogging, LineAtVelocityOverPitchWithItsAmplitude) {
  DisturbanceParams d = silent();
  d.cogging.amplitude_N = 2.0;
  const double fs = 1000.0;
  for (double v : {0.1, 0.07}) {
    ForceDisturbance gen(d, fs, 1);
    std::vector<double> fx;
    for (int k = 0; k < 10000; ++k) fx.push_back(gen.sample(k / fs, 0.3 + v * k / fs, 0.0)[0]);
    const auto [f, a] = peak(fx, fs, 2.0, 12.0, 0.002);
    EXPECT_NEAR(f, v / d.cogging.pitch_m, 0.01) << "v = " << v;
    EXPECT_NEAR(a, 2.0, 0.02);
  }
  EXPECT_NEAR(0.1 / d.cogging.pitch_m, 6.54, 0.001);  // the paper's 6.54 Hz at 0.1 m/s
}

TEST(GravityCanceller, ModeLineFollowsBeamModeShape) {
  DisturbanceParams d = silent();
  d.gravity_canceller.mode_force_amplitude_N = 1.0;
  d.gravity_canceller.mode_linewidth_hz = 0.0;
  const auto& gc = d.gravity_canceller;
  EXPECT_NEAR(gc.transmission(0.0), 1.0, 1e-15);
  EXPECT_NEAR(gc.transmission(0.5), 0.0, 1e-15);
  EXPECT_NEAR(gc.transmission(0.15), std::cos(kPi * 0.15), 1e-15);
  const double fs = 1000.0;
  for (double y : {0.15, 0.45}) {
    ForceDisturbance gen(d, fs, 3);
    std::vector<double> fx;
    for (int k = 0; k < 8000; ++k) fx.push_back(gen.sample(k / fs, 0.0, y)[0]);
    const auto [f, a] = peak(fx, fs, 5.0, 10.0, 0.005);
    EXPECT_NEAR(f, 7.5, 0.01);
    EXPECT_NEAR(a, std::cos(kPi * y), 0.01);
  }
}

TEST(ShapedNoise, BandNoiseHasTheRequestedRmsAndBand) {
  DisturbanceParams d = silent();
  d.gravity_canceller.band_force_rms_N = 0.5;
  const double fs = 1000.0;
  ForceDisturbance gen(d, fs, 11);
  const int n = 400000;
  double s2 = 0;
  for (int k = 0; k < n; ++k) {
    const double f = gen.sample(k / fs, 0, 0)[0];
    s2 += f * f;
  }
  EXPECT_NEAR(std::sqrt(s2 / n), 0.5, 0.5 * 0.03);
  // The band-pass passes 7 Hz and blocks 1 Hz and 50 Hz (4th-order skirts).
  const SosCascade bp = butterworth_bandpass(5.0, 10.0, fs);
  auto mag = [&](double f) { return std::abs(bp.frf(2 * kPi * f)); };
  // exact closed form of the prewarped bilinear 4th-order Butterworth HP(5 Hz) x LP(10 Hz):
  // |H| = 1/sqrt(1 + W_lo^-8) / sqrt(1 + W_hi^8), W_c = tan(pi f / fs) / tan(pi f_c / fs)
  for (double f : {1.0, 3.0, 5.0, 7.0, 10.0, 20.0, 50.0, 200.0}) {
    const double t = std::tan(kPi * f / fs);
    const double wl = t / std::tan(kPi * 5.0 / fs), wh = t / std::tan(kPi * 10.0 / fs);
    const double ref = 1.0 / std::sqrt(1.0 + std::pow(wl, -8)) / std::sqrt(1.0 + std::pow(wh, 8));
    EXPECT_NEAR(mag(f), ref, 1e-9 * ref + 1e-15) << f << " Hz";
  }
}

TEST(Randomness, SeededStreamsReproduceAndDiffer) {
  DisturbanceParams d;  // all sources on
  ForceDisturbance a(d, 1000.0, 42), b(d, 1000.0, 42), c(d, 1000.0, 43);
  bool differs = false;
  for (int k = 0; k < 2000; ++k) {
    const Vec6 fa = a.sample(k * 1e-3, 0.1 * k * 1e-3, 0.0);
    const Vec6 fb = b.sample(k * 1e-3, 0.1 * k * 1e-3, 0.0);
    const Vec6 fc = c.sample(k * 1e-3, 0.1 * k * 1e-3, 0.0);
    ASSERT_EQ(fa, fb);
    if (fa != fc) differs = true;
  }
  EXPECT_TRUE(differs);
  // Independent streams per source: the band noise does not change when the ground noise is off.
  DisturbanceParams d2 = d;
  d2.ground.broadband_force_rms_N = 0.0;
  ForceDisturbance e(d, 1000.0, 7), f(d2, 1000.0, 7);
  for (int k = 0; k < 500; ++k) {
    e.sample(k * 1e-3, 0, 0);
    f.sample(k * 1e-3, 0, 0);
    ASSERT_EQ(e.last_parts().gc_band, f.last_parts().gc_band);
  }
}

TEST(SensorModel, NoiseIsZeroMeanUnitVarianceAndQuantized) {
  SensorParams p;
  p.noise_rms_count = Vec6::Constant(2.0);
  p.quantize = false;
  SensorModel s(p, 5);
  const int n = 200000;
  double m = 0, v = 0;
  for (int k = 0; k < n; ++k) {
    const double x = s.measure(Vec6::Zero())[3];
    m += x;
    v += x * x;
  }
  m /= n;
  v = v / n - m * m;
  EXPECT_NEAR(m, 0.0, 5 * 2.0 / std::sqrt(n));
  EXPECT_NEAR(std::sqrt(v), 2.0, 0.02);
  p.quantize = true;
  SensorModel q(p, 5);
  for (int k = 0; k < 100; ++k) {
    const Vec6 y = q.measure(Vec6::Constant(10.3));
    for (int i = 0; i < 6; ++i) EXPECT_EQ(y[i], std::round(y[i]));
  }
}

TEST(DisturbanceParams, RejectsUnphysicalValues) {
  DisturbanceParams d;
  d.cogging.pitch_m = -0.01;
  EXPECT_THROW(d.validate(), std::invalid_argument);
  d = DisturbanceParams{};
  d.ground.floor_modes[0].damping = 0.0;
  EXPECT_THROW(d.validate(), std::invalid_argument);
  d = DisturbanceParams{};
  d.sensor.noise_rms_count[2] = -1;
  EXPECT_THROW(d.validate(), std::invalid_argument);
}

// xoshiro256** against its definition, by hand from the state {1, 2, 3, 4}:
//   1st: rotl(2 * 5, 7) * 9 = 1280 * 9 = 11520; state -> {7, 0, 262146, rotl(6, 45)}
//   2nd: rotl(0, 7) * 9 = 0;                    state -> {7 ^ 6 * 2^45, 262149, 262149, ...}
//   3rd: rotl(262149 * 5, 7) * 9 = 1310745 * 128 * 9 = 1509978240
TEST(Xoshiro256ss, MatchesTheReferenceRecurrenceAndIsUniform) {
  Xoshiro256ss g(1, 2, 3, 4);
  EXPECT_EQ(g(), 11520u);
  EXPECT_EQ(g(), 0u);
  EXPECT_EQ(g(), 1509978240u);
  // Seeded from a stream: same seed, same sequence; bits balanced (each of the 64 bits set in
  // 50 % +- 1 % of 100000 draws: 5 sigma is 0.8 %).
  std::mt19937_64 a(42), b(42);
  Xoshiro256ss x(a), y(b);
  std::array<int, 64> ones{};
  const int n = 100000;
  for (int k = 0; k < n; ++k) {
    const std::uint64_t v = x();
    ASSERT_EQ(v, y());
    for (int bit = 0; bit < 64; ++bit) ones[bit] += static_cast<int>((v >> bit) & 1u);
  }
  for (int bit = 0; bit < 64; ++bit) EXPECT_NEAR(ones[bit] / double(n), 0.5, 0.01) << "bit " << bit;
}
