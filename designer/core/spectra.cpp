#include "designer/core/spectra.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <mutex>
#include <stdexcept>
#include <utility>

namespace scantwin::designer {

std::vector<double> hann_window(std::size_t n) {
  if (n < 2) throw std::invalid_argument("hann_window: need n >= 2");
  std::vector<double> w(n);
  for (std::size_t i = 0; i < n; ++i) w[i] = 0.5 * (1.0 - std::cos(2.0 * M_PI * static_cast<double>(i) / static_cast<double>(n - 1)));
  return w;
}

namespace {
// Mean-removed, windowed samples y(a, n) = w_n (x_a,n - mean_a), and sum(w).
Eigen::Matrix<double, kNumAxes, Eigen::Dynamic> windowed(const RegionRecord& region, double& wsum) {
  const Eigen::Index n = region.error.cols();
  if (n < 2 || static_cast<std::size_t>(n) != region.t_s.size())
    throw std::invalid_argument("region " + std::to_string(region.region) + ": need >= 2 samples with time stamps");
  const auto w = hann_window(static_cast<std::size_t>(n));
  Eigen::Matrix<double, kNumAxes, Eigen::Dynamic> y(kNumAxes, n);
  const Vec6 mean = region.error.rowwise().mean();
  wsum = 0.0;
  for (Eigen::Index i = 0; i < n; ++i) {
    y.col(i) = w[i] * (region.error.col(i) - mean);
    wsum += w[i];
  }
  // The Hann window of n samples sums to (n - 1) / 2, but of 2 samples it is all zero: 2 / wsum would be
  // inf and every spectrum 0 * inf = NaN.
  if (!(wsum > 0.0) || !std::isfinite(wsum))
    throw std::invalid_argument("region " + std::to_string(region.region) + ": " + std::to_string(n) +
                                " samples give a Hann window of zero sum (need >= 3)");
  return y;
}
}  // namespace

namespace {

// FFTW's planner (plan creation and destruction) is not thread-safe; fftw_execute on distinct plans is.
// Every plan made here (NUFFT plans, FftwPlanCache) is made and destroyed under this one mutex, so that
// design_axes may design axes in parallel threads (design.h).
std::mutex& fftw_planner_mutex() {
  static std::mutex m;
  return m;
}

// Direct sum: E(f_k) = sum_n y_n exp(-j theta_k n), theta_k = 2 pi f_k T, for every k. The phasor
// advances by one complex multiplication per sample, resynchronized exactly every kResync samples
// (bounds the recurrence's drift to ~kResync ulp). O(n * frequencies): used for few frequencies.
// Rows of y: all kNumAxes axes, or one (then out[k](axis) only; per component the same operations in
// the same order, so the one-axis sum is bit for bit that axis of the six-axis sum).
template <int Rows>
void dtft_direct(const Eigen::Matrix<double, Rows, Eigen::Dynamic>& y, double period_s,
                 const std::vector<double>& freq_hz, double scale, std::vector<Vec6c>& out, int axis0 = 0) {
  constexpr Eigen::Index kResync = 64;
  const Eigen::Index n = y.cols();
  for (std::size_t k = 0; k < freq_hz.size(); ++k) {
    const double theta = -2.0 * M_PI * freq_hz[k] * period_s;  // rad per sample
    const cdouble step = std::polar(1.0, theta);
    Eigen::Matrix<double, Rows, 1> re = Eigen::Matrix<double, Rows, 1>::Zero(), im = re;
    cdouble p(1.0, 0.0);
    for (Eigen::Index i = 0; i < n; ++i) {
      if (i % kResync == 0) p = std::polar(1.0, theta * static_cast<double>(i));
      re += p.real() * y.col(i);
      im += p.imag() * y.col(i);
      p *= step;
    }
    for (int a = 0; a < Rows; ++a) out[k](axis0 + a) = scale * cdouble(re(a), im(a));
  }
}

// The NUFFT's plans (6 in-place backward transforms of length M), one per M, created once with
// FFTW_ESTIMATE and kept for the process (executed on each call's own fftw_malloc'd grid with
// fftw_execute_dft, which is thread-safe; FFTW's planner is not, hence the mutex).
fftw_plan nufft_plan(int M, int howmany, fftw_complex* grid) {
  static std::map<std::pair<int, int>, fftw_plan> plans;
  const std::lock_guard<std::mutex> lock(fftw_planner_mutex());
  auto it = plans.find({M, howmany});
  if (it != plans.end()) return it->second;
  // `howmany` transforms of length M, axis a at grid[a * M ...]. FFTW_ESTIMATE does not touch the arrays.
  const fftw_plan plan =
      fftw_plan_many_dft(1, &M, howmany, grid, nullptr, 1, M, grid, nullptr, 1, M, FFTW_BACKWARD, FFTW_ESTIMATE);
  if (plan) plans.emplace(std::make_pair(M, howmany), plan);
  return plan;
}

// The same sums by a non-uniform FFT with Gaussian gridding (Greengard & Lee, SIAM Review 46 (2004),
// "Accelerating the nonuniform fast Fourier transform", type 2 with oversampling R = 2 and M_sp = 12
// grid points on each side: error ~ exp(-9 pi) = 5e-13 relative to the sum of |y|, i.e. exact for
// every use here). With theta = -2 pi f T (rad per sample), c = floor(n / 2), the modes q = i - c and
// F(q) = y_{q + c}:
//   E = sum_i y_i exp(j theta i) = exp(j theta c) f(theta),  f(x) = sum_q F(q) exp(j q x).
// Gaussian g(x) = sum_l exp(-(x - 2 pi l)^2 / (4 tau)) has Fourier coefficients G(q) = sqrt(tau / pi)
// exp(-q^2 tau); with H(q) = F(q) / G(q) and h(y) = sum_q H(q) exp(j q y) (one FFT of size M = 2 n),
//   f(x) = (1 / M) sum_m h(2 pi m / M) g(x - 2 pi m / M)   (trapezoid rule, exact up to the error above),
// of which only the 2 M_sp grid points nearest to x matter. tau = pi M_sp / (n^2 R (R - 1/2)).
// Cost O(6 M log M + 24 frequencies) per region instead of O(6 n frequencies).
// Rows: all kNumAxes axes or one (axis0; one transform instead of six, equal to rounding).
template <int Rows>
void dtft_nufft(const Eigen::Matrix<double, Rows, Eigen::Dynamic>& y, double period_s,
                const std::vector<double>& freq_hz, double scale, std::vector<Vec6c>& out, int axis0 = 0) {
  constexpr int kSpread = 12;       // M_sp
  constexpr double kOversample = 2.0;  // R
  const Eigen::Index n = y.cols();
  const Eigen::Index c = n / 2;
  const Eigen::Index M = 2 * n;
  const double tau = M_PI * kSpread / (static_cast<double>(n) * static_cast<double>(n) * kOversample * (kOversample - 0.5));
  fftw_complex* grid = static_cast<fftw_complex*>(fftw_malloc(sizeof(fftw_complex) * static_cast<std::size_t>(M * Rows)));
  if (!grid) throw std::runtime_error("FFTW: out of memory");
  const fftw_plan plan = nufft_plan(static_cast<int>(M), Rows, grid);
  if (!plan) {
    fftw_free(grid);
    throw std::runtime_error("FFTW: cannot create the NUFFT plan");
  }
  // H(q) = F(q) / G(q) at index q mod M, zero elsewhere.
  std::fill(&grid[0][0], &grid[0][0] + 2 * M * Rows, 0.0);
  const double inv_g0 = std::sqrt(M_PI / tau);
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Index q = i - c;
    const double w = inv_g0 * std::exp(static_cast<double>(q) * static_cast<double>(q) * tau);
    const Eigen::Index idx = q >= 0 ? q : q + M;
    for (int a = 0; a < Rows; ++a) grid[a * M + idx][0] = w * y(a, i);
  }
  fftw_execute_dft(plan, grid, grid);  // grid[a M + m] = h_a(2 pi m / M)
  const double h = 2.0 * M_PI / static_cast<double>(M);
  for (std::size_t k = 0; k < freq_hz.size(); ++k) {
    const double theta = -2.0 * M_PI * freq_hz[k] * period_s;
    double x = std::fmod(theta, 2.0 * M_PI);  // E = exp(j theta c) f(theta), theta = -2 pi f T
    if (x < 0.0) x += 2.0 * M_PI;
    const Eigen::Index m0 = static_cast<Eigen::Index>(std::floor(x / h));
    Eigen::Matrix<double, Rows, 1> re = Eigen::Matrix<double, Rows, 1>::Zero(), im = re;
    for (Eigen::Index m = m0 - kSpread + 1; m <= m0 + kSpread; ++m) {
      const double d = x - static_cast<double>(m) * h;
      const double g = std::exp(-d * d / (4.0 * tau));
      Eigen::Index idx = m % M;
      if (idx < 0) idx += M;
      for (int a = 0; a < Rows; ++a) {
        re(a) += g * grid[a * M + idx][0];
        im(a) += g * grid[a * M + idx][1];
      }
    }
    const cdouble shift = std::polar(1.0 / static_cast<double>(M), theta * static_cast<double>(c));  // exp(j theta c) / M
    for (int a = 0; a < Rows; ++a) out[k](axis0 + a) = scale * shift * cdouble(re(a), im(a));
  }
  fftw_free(grid);
}

}  // namespace

namespace {
// region_spectra_at for every axis (axis < 0) or only `axis` (the other entries 0).
RegionSpectra spectra_at(const ScanRecord& record, const std::vector<double>& freq_hz, int axis) {
  if (record.regions.empty()) throw std::invalid_argument("region_spectra_at: the record has no regions");
  for (double f : freq_hz)
    if (!std::isfinite(f)) throw std::invalid_argument("region_spectra_at: frequency is not finite");
  RegionSpectra out(record.regions.size(), std::vector<Vec6c>(freq_hz.size(), Vec6c::Zero()));
  for (std::size_t r = 0; r < record.regions.size(); ++r) {
    const RegionRecord& region = record.regions[r];
    if (!(region.sample_period_s > 0.0))
      throw std::invalid_argument("region " + std::to_string(region.region) + ": sample period must be > 0");
    double wsum = 0.0;
    const auto y = windowed(region, wsum);
    // The NUFFT costs about as much as 64 directly summed frequencies (6 FFTs of 2 n points).
    const bool nufft = freq_hz.size() >= 64 && y.cols() >= 256;
    if (axis >= 0) {
      const Eigen::Matrix<double, 1, Eigen::Dynamic> row = y.row(axis);
      if (nufft) dtft_nufft(row, region.sample_period_s, freq_hz, 2.0 / wsum, out[r], axis);
      else dtft_direct(row, region.sample_period_s, freq_hz, 2.0 / wsum, out[r], axis);
    } else if (nufft) {
      dtft_nufft(y, region.sample_period_s, freq_hz, 2.0 / wsum, out[r]);
    } else {
      dtft_direct(y, region.sample_period_s, freq_hz, 2.0 / wsum, out[r]);
    }
    for (std::size_t k = 0; k < freq_hz.size(); ++k)
      if (!out[r][k].allFinite())
        throw std::invalid_argument("region " + std::to_string(region.region) + ": the spectrum at " +
                                    std::to_string(freq_hz[k]) + " Hz is not finite (non-finite or huge errors?)");
  }
  return out;
}
}  // namespace

RegionSpectra region_spectra_at(const ScanRecord& record, const std::vector<double>& freq_hz) {
  return spectra_at(record, freq_hz, -1);
}

std::vector<Vec6> average_amplitude_at(const ScanRecord& record, const std::vector<double>& freq_hz, int axis) {
  if (axis < 0 || axis >= kNumAxes) throw std::invalid_argument("average_amplitude_at: axis index out of range");
  return average_amplitude(spectra_at(record, freq_hz, axis));
}

std::vector<Vec6> average_amplitude(const RegionSpectra& spectra) {
  if (spectra.empty()) throw std::invalid_argument("average_amplitude: no regions");
  const std::size_t nf = spectra.front().size();
  std::vector<Vec6> avg(nf, Vec6::Zero());
  for (const auto& reg : spectra) {
    if (reg.size() != nf) throw std::invalid_argument("average_amplitude: regions on different grids");
    for (std::size_t k = 0; k < nf; ++k) avg[k] += reg[k].cwiseAbs();
  }
  for (auto& v : avg) v /= static_cast<double>(spectra.size());
  return avg;
}

FftwPlanCache::~FftwPlanCache() {
  const std::lock_guard<std::mutex> lock(fftw_planner_mutex());
  for (auto& [n, p] : plans_) {
    fftw_destroy_plan(p.forward);
    if (p.backward) fftw_destroy_plan(p.backward);
    fftw_free(p.real);
    fftw_free(p.spec);
  }
}

FftwPlanCache::Plan& FftwPlanCache::get(std::size_t n) {
  auto it = plans_.find(n);
  if (it != plans_.end()) return it->second;
  const std::lock_guard<std::mutex> lock(fftw_planner_mutex());
  Plan p;
  p.n = n;
  p.real = static_cast<double*>(fftw_malloc(sizeof(double) * n));
  p.spec = static_cast<fftw_complex*>(fftw_malloc(sizeof(fftw_complex) * (n / 2 + 1)));
  if (!p.real || !p.spec) throw std::runtime_error("FFTW: out of memory");
  p.forward = fftw_plan_dft_r2c_1d(static_cast<int>(n), p.real, p.spec, FFTW_ESTIMATE);
  if (with_backward_) p.backward = fftw_plan_dft_c2r_1d(static_cast<int>(n), p.spec, p.real, FFTW_ESTIMATE);
  if (!p.forward || (with_backward_ && !p.backward)) throw std::runtime_error("FFTW: cannot create plans");
  return plans_.emplace(n, p).first->second;
}

BinSpectrum FftSpectrumAnalyzer::region_spectrum(const RegionRecord& region, int only_axis) {
  if (only_axis < -1 || only_axis >= kNumAxes) throw std::invalid_argument("region_spectrum: axis index out of range");
  double wsum = 0.0;
  const auto y = windowed(region, wsum);
  const std::size_t n = static_cast<std::size_t>(y.cols());
  FftwPlanCache::Plan& p = plans_.get(n);
  BinSpectrum s;
  const std::size_t nb = n / 2 + 1;
  s.freq_hz.resize(nb);
  s.amplitude.assign(nb, Vec6::Zero());
  for (std::size_t k = 0; k < nb; ++k) s.freq_hz[k] = static_cast<double>(k) / (static_cast<double>(n) * region.sample_period_s);
  for (int a = 0; a < kNumAxes; ++a) {
    if (only_axis >= 0 && a != only_axis) continue;
    for (std::size_t i = 0; i < n; ++i) p.real[i] = y(a, static_cast<Eigen::Index>(i));
    fftw_execute(p.forward);
    for (std::size_t k = 0; k < nb; ++k) s.amplitude[k](a) = 2.0 / wsum * std::hypot(p.spec[k][0], p.spec[k][1]);
  }
  return s;
}

}  // namespace scantwin::designer
