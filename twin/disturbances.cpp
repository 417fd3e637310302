#include "twin/disturbances.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace scantwin::twin {

namespace {
constexpr double kPi = 3.14159265358979323846;

void require(bool ok, const std::string& field, const char* what) {
  if (!ok) throw std::invalid_argument("disturbances." + field + ": " + what);
}
bool finite_nonneg(const Vec6& v) { return v.allFinite() && (v.array() >= 0.0).all(); }
}  // namespace

std::mt19937_64 make_stream(std::uint64_t seed, RandomSource source) {
  const auto id = static_cast<std::uint64_t>(source);
  std::seed_seq seq{static_cast<std::uint32_t>(seed & 0xFFFFFFFFu), static_cast<std::uint32_t>(seed >> 32),
                    static_cast<std::uint32_t>(id), 0x5CA4u};
  return std::mt19937_64(seq);
}

void CoggingParams::validate() const {
  require(std::isfinite(amplitude_N) && amplitude_N >= 0.0, "cogging.amplitude_N", "must be finite and >= 0 N");
  require(std::isfinite(pitch_m) && pitch_m > 1e-4 && pitch_m < 1.0, "cogging.pitch_m",
          "must be in (0.1 mm, 1 m)");
  require(std::isfinite(phase_rad), "cogging.phase_rad", "must be finite");
  require(coupling.allFinite(), "cogging.coupling", "must be finite");
}

void GravityCancellerParams::validate() const {
  require(std::isfinite(band_lo_hz) && band_lo_hz > 0.0, "gravity_canceller.band_lo_hz", "must be > 0 Hz");
  require(std::isfinite(band_hi_hz) && band_hi_hz > band_lo_hz, "gravity_canceller.band_hi_hz",
          "must be > band_lo_hz");
  require(std::isfinite(band_force_rms_N) && band_force_rms_N >= 0.0, "gravity_canceller.band_force_rms_N",
          "must be finite and >= 0 N");
  require(band_coupling.allFinite(), "gravity_canceller.band_coupling", "must be finite");
  require(std::isfinite(mode_freq_hz) && mode_freq_hz > 0.0, "gravity_canceller.mode_freq_hz", "must be > 0 Hz");
  require(std::isfinite(mode_force_amplitude_N) && mode_force_amplitude_N >= 0.0,
          "gravity_canceller.mode_force_amplitude_N", "must be finite and >= 0 N");
  require(std::isfinite(mode_linewidth_hz) && mode_linewidth_hz >= 0.0 && mode_linewidth_hz <= 1.0,
          "gravity_canceller.mode_linewidth_hz", "must be in [0, 1] Hz");
  require(std::isfinite(beam_length_m) && beam_length_m > 0.0, "gravity_canceller.beam_length_m", "must be > 0 m");
  require(std::isfinite(beam_center_y_m), "gravity_canceller.beam_center_y_m", "must be finite");
  require(mode_coupling.allFinite(), "gravity_canceller.mode_coupling", "must be finite");
}

double GravityCancellerParams::transmission(double y_m) const {
  const double u = (y_m - beam_center_y_m) / beam_length_m;  // -1/2 .. 1/2 between the supports
  if (std::abs(u) >= 0.5) return 0.0;
  return std::cos(kPi * u);  // first bending mode of a simply supported beam
}

void GroundParams::validate() const {
  require(std::isfinite(broadband_force_rms_N) && broadband_force_rms_N >= 0.0, "ground.broadband_force_rms_N",
          "must be finite and >= 0 N");
  require(std::isfinite(broadband_corner_hz) && broadband_corner_hz > 0.0, "ground.broadband_corner_hz",
          "must be > 0 Hz");
  for (std::size_t i = 0; i < floor_modes.size(); ++i) {
    const auto& m = floor_modes[i];
    const std::string f = "ground.floor_modes[" + std::to_string(i) + "]";
    require(std::isfinite(m.freq_hz) && m.freq_hz > 0.0, f + ".freq_hz", "must be > 0 Hz");
    require(std::isfinite(m.damping) && m.damping > 0.0 && m.damping < 1.0, f + ".damping", "must be in (0, 1)");
    require(std::isfinite(m.force_rms_N) && m.force_rms_N >= 0.0, f + ".force_rms_N", "must be finite and >= 0 N");
  }
  require(coupling.allFinite(), "ground.coupling", "must be finite");
}

void SensorParams::validate() const {
  require(finite_nonneg(noise_rms_count), "sensor.noise_rms_count", "must be finite and >= 0 count");
}

void DisturbanceParams::validate() const {
  cogging.validate();
  gravity_canceller.validate();
  ground.validate();
  sensor.validate();
  require(update_decimation >= 1 && update_decimation <= 100, "update_decimation", "must be in 1..100");
}

// ---- shaping filters ----

Biquad butterworth_lowpass_section(double f0, double q, double fs) {
  const double w0 = 2 * kPi * f0;
  TransferFunction tf{{w0 * w0}, {1.0, w0 / q, w0 * w0}};
  return tustin_biquad(tf, 1.0 / fs, w0);
}
Biquad butterworth_highpass_section(double f0, double q, double fs) {
  const double w0 = 2 * kPi * f0;
  TransferFunction tf{{1.0, 0.0, 0.0}, {1.0, w0 / q, w0 * w0}};
  return tustin_biquad(tf, 1.0 / fs, w0);
}
Biquad resonator_section(double f0, double zeta, double fs) {
  const double w0 = 2 * kPi * f0;
  TransferFunction tf{{w0 * w0}, {1.0, 2.0 * zeta * w0, w0 * w0}};
  return tustin_biquad(tf, 1.0 / fs, w0);
}
SosCascade butterworth_bandpass(double lo, double hi, double fs) {
  if (!(lo > 0.0) || !(hi > lo) || !(hi < 0.5 * fs))
    throw std::invalid_argument("butterworth_bandpass: need 0 < lo < hi < fs/2");
  // 4th-order Butterworth: section qualities 1/(2 cos(pi/8)) and 1/(2 cos(3 pi/8)).
  const double q1 = 1.0 / (2.0 * std::cos(kPi / 8.0)), q2 = 1.0 / (2.0 * std::cos(3.0 * kPi / 8.0));
  SosCascade c;
  c.Ts_s = 1.0 / fs;
  c.sections = {butterworth_highpass_section(lo, q1, fs), butterworth_highpass_section(lo, q2, fs),
                butterworth_lowpass_section(hi, q1, fs), butterworth_lowpass_section(hi, q2, fs)};
  return c;
}

ShapedNoise::ShapedNoise(SosCascade shape, double rms) : filter_(shape) {
  // Output variance for unit white input = sum of the squared impulse response (exact H2 norm).
  SosFilter h(shape);
  double energy = 0.0, window = 0.0;
  const long max_n = 20'000'000;
  for (long n = 0; n < max_n; ++n) {
    const double v = h.step(n == 0 ? 1.0 : 0.0);
    energy += v * v;
    window += v * v;
    if ((n + 1) % 4096 == 0) {
      if (n > 8192 && window <= 1e-15 * energy) break;
      window = 0.0;
    }
    if (n + 1 == max_n) throw std::logic_error("ShapedNoise: impulse response does not decay (unstable shape)");
  }
  if (!(energy > 0.0) || !std::isfinite(energy)) throw std::logic_error("ShapedNoise: zero or non-finite H2 norm");
  gain_ = rms / std::sqrt(energy);
}

// ---- force disturbance ----

ForceDisturbance::ForceDisturbance(const DisturbanceParams& params, double sub_rate_hz, std::uint64_t seed)
    : p_(params),
      dt_(1.0 / sub_rate_hz),
      rng_band_(make_stream(seed, RandomSource::gc_band)),
      rng_mode_(make_stream(seed, RandomSource::gc_mode)),
      rng_ground_(make_stream(seed, RandomSource::ground_broadband)),
      rng_floor_(make_stream(seed, RandomSource::ground_floor_modes)) {
  p_.validate();
  if (!(sub_rate_hz > 0.0) || !std::isfinite(sub_rate_hz))
    throw std::invalid_argument("ForceDisturbance: sub_rate_hz must be > 0");
  const double fs = sub_rate_hz;
  const auto& gc = p_.gravity_canceller;
  if (!(gc.band_hi_hz < 0.45 * fs) || !(p_.ground.broadband_corner_hz < 0.45 * fs))
    throw std::invalid_argument("ForceDisturbance: disturbance bands must lie below 0.45 x the sub-rate " +
                                std::to_string(fs) + " Hz (reduce disturbances.update_decimation)");
  band_ = ShapedNoise(butterworth_bandpass(gc.band_lo_hz, gc.band_hi_hz, fs), gc.band_force_rms_N);
  SosCascade lp;
  lp.Ts_s = dt_;
  lp.sections = {butterworth_lowpass_section(p_.ground.broadband_corner_hz, std::sqrt(0.5), fs)};
  ground_broadband_ = ShapedNoise(lp, p_.ground.broadband_force_rms_N);
  for (const auto& m : p_.ground.floor_modes) {
    if (!(m.freq_hz < 0.45 * fs))
      throw std::invalid_argument("ForceDisturbance: floor mode above 0.45 x the sub-rate");
    SosCascade r;
    r.Ts_s = dt_;
    r.sections = {resonator_section(m.freq_hz, m.damping, fs)};
    floor_.emplace_back(r, m.force_rms_N);
  }
  std::uniform_real_distribution<double> phase(0.0, 2.0 * kPi);
  mode_phase_ = phase(rng_mode_);
  // Wiener phase noise: increment variance 2 pi FWHM dt gives a Lorentzian line of that FWHM.
  mode_phase_step_sigma_ = std::sqrt(2.0 * kPi * gc.mode_linewidth_hz * dt_);
}

Vec6 ForceDisturbance::sample(double t, double x, double y) {
  const auto& gc = p_.gravity_canceller;
  const auto& cg = p_.cogging;
  // Cogging: F = A sin(2 pi x / p + phi), position dependent (paper 2.2: "repetitive ... cogging").
  parts_.cogging = (cg.amplitude_N * std::sin(2.0 * kPi * x / cg.pitch_m + cg.phase_rad)) * cg.coupling;
  // Coarse stage through the gravity canceller: 5-10 Hz band and the 7.5 Hz beam mode.
  parts_.gc_band = band_.step(n_band_(rng_band_)) * gc.band_coupling;
  mode_phase_ += mode_phase_step_sigma_ * n_mode_(rng_mode_);
  parts_.gc_mode = (gc.mode_force_amplitude_N * gc.transmission(y) *
                    std::sin(2.0 * kPi * gc.mode_freq_hz * t + mode_phase_)) *
                   gc.mode_coupling;
  // Ground: broadband plus floor modes.
  double g = ground_broadband_.step(n_ground_(rng_ground_));
  for (auto& f : floor_) g += f.step(n_floor_(rng_floor_));
  parts_.ground = g * p_.ground.coupling;
  return parts_.cogging + parts_.gc_band + parts_.gc_mode + parts_.ground;
}

namespace {
Xoshiro256ss sensor_generator(std::uint64_t seed) {
  std::mt19937_64 stream = make_stream(seed, RandomSource::sensor_noise);
  return Xoshiro256ss(stream);
}
}  // namespace

SensorModel::SensorModel(const SensorParams& params, std::uint64_t seed)
    : rng_(sensor_generator(seed)), sigma_(params.noise_rms_count), quantize_(params.quantize) {
  params.validate();
}

}  // namespace scantwin::twin
