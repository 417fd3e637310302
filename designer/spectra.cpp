#include "designer/spectra.h"

#include <cmath>
#include <stdexcept>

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
  return y;
}
}  // namespace

RegionSpectra region_spectra_at(const ScanRecord& record, const std::vector<double>& freq_hz) {
  if (record.regions.empty()) throw std::invalid_argument("region_spectra_at: the record has no regions");
  RegionSpectra out(record.regions.size(), std::vector<Vec6c>(freq_hz.size()));
  constexpr Eigen::Index kResync = 64;  // exact phasor every 64 samples bounds the recurrence's drift
  for (std::size_t r = 0; r < record.regions.size(); ++r) {
    const RegionRecord& region = record.regions[r];
    if (!(region.sample_period_s > 0.0))
      throw std::invalid_argument("region " + std::to_string(region.region) + ": sample period must be > 0");
    double wsum = 0.0;
    const auto y = windowed(region, wsum);
    const Eigen::Index n = y.cols();
    const double scale = 2.0 / wsum;
    for (std::size_t k = 0; k < freq_hz.size(); ++k) {
      const double theta = -2.0 * M_PI * freq_hz[k] * region.sample_period_s;  // rad per sample
      const cdouble step = std::polar(1.0, theta);
      Eigen::Matrix<double, kNumAxes, 1> re = Eigen::Matrix<double, kNumAxes, 1>::Zero(), im = re;
      cdouble p(1.0, 0.0);
      for (Eigen::Index i = 0; i < n; ++i) {
        if (i % kResync == 0) p = std::polar(1.0, theta * static_cast<double>(i));
        re += p.real() * y.col(i);
        im += p.imag() * y.col(i);
        p *= step;
      }
      for (int a = 0; a < kNumAxes; ++a) out[r][k](a) = scale * cdouble(re(a), im(a));
    }
  }
  return out;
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

FftSpectrumAnalyzer::~FftSpectrumAnalyzer() {
  for (auto& [n, p] : plans_) {
    fftw_destroy_plan(p.plan);
    fftw_free(p.in);
    fftw_free(p.out);
  }
}

FftSpectrumAnalyzer::Plan& FftSpectrumAnalyzer::plan_for(std::size_t n) {
  auto it = plans_.find(n);
  if (it != plans_.end()) return it->second;
  Plan p;
  p.n = n;
  p.in = static_cast<double*>(fftw_malloc(sizeof(double) * n));
  p.out = static_cast<fftw_complex*>(fftw_malloc(sizeof(fftw_complex) * (n / 2 + 1)));
  if (!p.in || !p.out) throw std::runtime_error("FFTW: out of memory");
  p.plan = fftw_plan_dft_r2c_1d(static_cast<int>(n), p.in, p.out, FFTW_ESTIMATE);
  if (!p.plan) throw std::runtime_error("FFTW: cannot create r2c plan");
  return plans_.emplace(n, p).first->second;
}

BinSpectrum FftSpectrumAnalyzer::region_spectrum(const RegionRecord& region) {
  double wsum = 0.0;
  const auto y = windowed(region, wsum);
  const std::size_t n = static_cast<std::size_t>(y.cols());
  Plan& p = plan_for(n);
  BinSpectrum s;
  const std::size_t nb = n / 2 + 1;
  s.freq_hz.resize(nb);
  s.amplitude.assign(nb, Vec6::Zero());
  for (std::size_t k = 0; k < nb; ++k) s.freq_hz[k] = static_cast<double>(k) / (static_cast<double>(n) * region.sample_period_s);
  for (int a = 0; a < kNumAxes; ++a) {
    for (std::size_t i = 0; i < n; ++i) p.in[i] = y(a, static_cast<Eigen::Index>(i));
    fftw_execute(p.plan);
    for (std::size_t k = 0; k < nb; ++k) s.amplitude[k](a) = 2.0 / wsum * std::hypot(p.out[k][0], p.out[k][1]);
  }
  return s;
}

}  // namespace scantwin::designer
