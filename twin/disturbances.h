// Disturbance model of the scan stage (paper sections 2.2 and 4.2). All sources are force / torque
// disturbances at the plant input, in N (x, y, z) and N m (tz, tx, ty), plus the sensor noise and
// quantization at the output (count; 1 count = 1 nm or 1 nrad).
//
// Physical story (what the twin models, and why the x error looks like the paper's Fig. 17):
//  * Motor cogging: the linear motor's magnet track of pitch p (m) produces a force ripple
//    F = A sin(2 pi x / p + phi) that depends on the position x only; at constant scan velocity v it
//    is a line at f = v / p (default 0.1 m/s / 15.29 mm = 6.54 Hz, the paper's omega_x = 41.1 rad/s).
//    It also couples, through the motor's offset from the centre of mass, into tz (and y).
//  * Coarse stage through the gravity canceller (paper 4.2: "vibrations from a coarse stage and a
//    ground transmitted through the gravity canceller"): the fine stage rides on a gravity canceller
//    (GC) carried by the coarse stage. (a) The coarse stage's servo error is band-limited random
//    motion, 5-10 Hz, transmitted by the GC's lateral/vertical stiffness: 4th-order Butterworth
//    band-pass filtered white noise. (b) The coarse stage's cross beam along y has its first bending
//    mode at 7.5 Hz, which the coarse-stage servo keeps oscillating (a sustained, narrow line with a
//    slowly wandering phase, linewidth ~0.01 Hz). The GC sits on the beam at the stage's y position,
//    so the transmitted amplitude follows the mode shape |cos(pi (y - y_c) / L)| (simply supported
//    beam of length L centred at y_c): large in the middle (scan regions 2 and 3, |y| = 0.15 m),
//    small near the supports (regions 1 and 4, |y| = 0.45 m) — paper 4.5: "regions 2 and 3 ... around
//    7.5 Hz".
//  * Ground vibration through the air bearings / GC: broadband (white noise, 2nd-order low-pass)
//    plus lightly damped floor modes (resonators driven by white noise).
//  * Sensor: white noise (count RMS per axis) added to the true position, then rounded to count.
//
// Every random source draws from its own std::mt19937_64, seeded from (scenario seed, source id) via
// std::seed_seq, so the sources are independent and a run is reproducible bit for bit.
// Random forces (GC band, GC mode phase, ground) are generated at a sub-rate
// (control rate / update_decimation, default 1 kHz, far above their < 100 Hz content) and linearly
// interpolated by the closed loop; sensor noise is drawn every control sample.
#pragma once

#include <array>
#include <cmath>
#include <complex>
#include <cstdint>
#include <random>
#include <vector>

#include "twin/frequency_response.h"
#include "twin/lti.h"
#include "twin/random.h"

namespace scantwin::twin {

// Independent random streams (source ids for the seed sequence).
enum class RandomSource : std::uint64_t {
  gc_band = 1,
  gc_mode = 2,
  ground_broadband = 3,
  ground_floor_modes = 4,
  sensor_noise = 5,
  identification = 6,
};
std::mt19937_64 make_stream(std::uint64_t seed, RandomSource source);

struct CoggingParams {
  double amplitude_N = 1.0;   // A, force ripple amplitude along x
  double pitch_m = 0.01529;   // magnet pitch p: f = v / p (0.1 m/s -> 6.540 Hz)
  double phase_rad = 0.0;     // phi
  Vec6 coupling = (Vec6() << 1.0, 0.05, 0.01, 0.0, 0.0, 0.0).finished();  // per axis, N/N or N m/N
  void validate() const;
};

struct GravityCancellerParams {
  // (a) band-limited coarse-stage vibration, RMS of the x force (N)
  double band_lo_hz = 5.0;
  double band_hi_hz = 10.0;
  double band_force_rms_N = 1.0;
  // Per axis input (added to u, so the x entry acts along f_x's line, fx_point_m). The tz, tx, ty
  // entries are torques of the canceller's own contact (N m per N) beyond that line. The torque
  // about y is then c_ty d + a_z (u + d) = (c_ty + a_z S_x) d: on the default loop S_x(6.5 - 7.5 Hz)
  // is ~0.15 at -140 deg, so the net x force's torque partly cancels the canceller's; a peak filter
  // drives S_x to ~0 there and ty rises (the paper's Fig. 18: "the interaction of the control input
  // from the x-axis is increased"; tx likewise through the tx sensor's +1 % of x, twin/plant.h).
  Vec6 band_coupling = (Vec6() << 1.0, 0.4, 0.02, 0.6, 0.05, 0.05).finished();
  // (b) 7.5 Hz beam mode, force amplitude (N) at the antinode
  double mode_freq_hz = 7.5;
  double mode_force_amplitude_N = 1.0;
  double mode_linewidth_hz = 0.01;  // phase random walk: Lorentzian FWHM
  double beam_length_m = 1.0;       // L, supports at y_c +- L/2
  double beam_center_y_m = 0.0;     // y_c
  Vec6 mode_coupling = (Vec6() << 1.0, 0.1, 0.01, 0.3, 0.02, 0.02).finished();
  void validate() const;
  // Mode-shape transmission at stage position y (m), in [0, 1].
  double transmission(double y_m) const;
};

struct FloorMode {
  double freq_hz = 12.0;
  double damping = 0.02;     // zeta
  double force_rms_N = 0.1;  // RMS of the x force from this mode
};

struct GroundParams {
  double broadband_force_rms_N = 0.1;
  double broadband_corner_hz = 50.0;  // 2nd-order Butterworth low-pass of the white noise
  std::vector<FloorMode> floor_modes = {{12.0, 0.02, 0.1}, {23.0, 0.03, 0.1}};
  Vec6 coupling = (Vec6() << 1.0, 1.0, 0.05, 1.0, 0.05, 0.05).finished();
  void validate() const;
};

struct SensorParams {
  Vec6 noise_rms_count = Vec6::Constant(0.3);
  bool quantize = true;  // round the measurement to integer count
  void validate() const;
};

struct DisturbanceParams {
  CoggingParams cogging;
  GravityCancellerParams gravity_canceller;
  GroundParams ground;
  SensorParams sensor;
  int update_decimation = 10;  // random forces at control_rate / update_decimation
  void validate() const;
};

// Prewarped-Tustin second-order sections (lti.h) of the shaping filters, prewarped at f0:
//   Butterworth low-pass  w0^2 / (s^2 + (w0/q) s + w0^2), high-pass s^2 / (...),
//   resonator            w0^2 / (s^2 + 2 zeta w0 s + w0^2).
Biquad butterworth_lowpass_section(double f0_hz, double q, double fs_hz);
Biquad butterworth_highpass_section(double f0_hz, double q, double fs_hz);
Biquad resonator_section(double f0_hz, double zeta, double fs_hz);
// 4th-order Butterworth band-pass: 4th-order high-pass at lo, 4th-order low-pass at hi (4 sections).
SosCascade butterworth_bandpass(double lo_hz, double hi_hz, double fs_hz);

// White noise through a cascade of biquads, scaled so that the output RMS is `rms` for the
// stationary process (the exact discrete H2 norm of the cascade, from its impulse response).
class ShapedNoise {
 public:
  ShapedNoise() = default;
  ShapedNoise(SosCascade shape, double rms);
  double step(double white_unit_variance) { return gain_ * filter_.step(white_unit_variance); }
  double gain() const { return gain_; }
  const SosCascade& shape() const { return filter_.cascade(); }

 private:
  SosFilter filter_;
  double gain_ = 0.0;
};

// Generator of the input-force disturbances (sum of all sources) at the sub-rate.
// sample(t, x, y) must be called with t increasing by exactly the sub-rate period.
class ForceDisturbance {
 public:
  ForceDisturbance(const DisturbanceParams& params, double sub_rate_hz, std::uint64_t seed);
  // Force vector (N, N m) at time t for the stage at (x, y) (m).
  Vec6 sample(double t_s, double x_m, double y_m);
  // Individual contributions of the last sample (for tests and diagnostics).
  struct Parts {
    Vec6 cogging = Vec6::Zero(), gc_band = Vec6::Zero(), gc_mode = Vec6::Zero(), ground = Vec6::Zero();
  };
  const Parts& last_parts() const { return parts_; }

 private:
  DisturbanceParams p_;
  double dt_;
  std::mt19937_64 rng_band_, rng_mode_, rng_ground_, rng_floor_;
  // One distribution per stream: std::normal_distribution caches a value between calls.
  std::normal_distribution<double> n_band_{0.0, 1.0}, n_mode_{0.0, 1.0}, n_ground_{0.0, 1.0}, n_floor_{0.0, 1.0};
  ShapedNoise band_, ground_broadband_;
  std::vector<ShapedNoise> floor_;
  double mode_phase_ = 0.0;
  double mode_phase_step_sigma_ = 0.0;
  Parts parts_;
};

// Sensor noise and quantization: measured = round(true + noise) (count).
// Noise: approximately Gaussian, Irwin-Hall sum of four 16-bit uniforms from ONE 64-bit draw
// (unit variance, bounded at +-2 sqrt(3) sigma) — cheap enough for every control sample. The draws
// come from xoshiro256** (twin/random.h) seeded from this source's mt19937_64 stream.
class SensorModel {
 public:
  SensorModel(const SensorParams& params, std::uint64_t seed);
  Vec6 measure(const Vec6& true_count) {
    Vec6 m;
    for (int i = 0; i < kNumAxes; ++i) {
      double v = true_count[i] + sigma_[i] * fast_normal();
      // round half away from zero via truncation (inline; |v| << 2^62 count)
      m[i] = quantize_ ? static_cast<double>(static_cast<long long>(v + (v >= 0.0 ? 0.5 : -0.5))) : v;
    }
    return m;
  }
  double fast_normal() {
    const std::uint64_t r = rng_();
    const double s = static_cast<double>(r & 0xFFFF) + static_cast<double>((r >> 16) & 0xFFFF) +
                     static_cast<double>((r >> 32) & 0xFFFF) + static_cast<double>(r >> 48);
    // each term uniform on {0..65535}: mean 32767.5, variance (65536^2 - 1) / 12
    return (s - 4.0 * 32767.5) * kScale;
  }

 private:
  static constexpr double kScale = 1.0 / 37837.227237206;  // 1 / sqrt(4 (65536^2 - 1) / 12)
  Xoshiro256ss rng_;
  Vec6 sigma_;
  bool quantize_;
};

}  // namespace scantwin::twin
