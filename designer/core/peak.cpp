#include "designer/core/peak.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "designer/core/spectra.h"

namespace scantwin::designer {

double parabola_vertex(double x0, double y0, double x1, double y1, double x2, double y2) {
  // Lagrange form; vertex of y = a x^2 + b x + c at -b / (2 a).
  const double d0 = (y1 - y0) / (x1 - x0), d1 = (y2 - y1) / (x2 - x1);
  const double a = (d1 - d0) / (x2 - x0);
  const double b = d0 - a * (x0 + x1);
  return -b / (2.0 * a);
}

PeakEstimate find_peak(const std::vector<double>& freq_hz, const std::vector<Vec6>& amplitude, int axis,
                       const std::optional<std::array<double, 2>>& band_hz) {
  if (freq_hz.size() != amplitude.size()) throw std::invalid_argument("find_peak: grid and amplitude sizes differ");
  if (axis < 0 || axis >= kNumAxes) throw std::invalid_argument("find_peak: axis index out of range");
  const double lo = band_hz ? (*band_hz)[0] : -INFINITY, hi = band_hz ? (*band_hz)[1] : INFINITY;
  std::size_t first = freq_hz.size(), last = 0;
  for (std::size_t k = 0; k < freq_hz.size(); ++k)
    if (freq_hz[k] >= lo && freq_hz[k] <= hi) {
      first = std::min(first, k);
      last = k;
    }
  if (first == freq_hz.size()) throw std::invalid_argument("find_peak: no FRF point inside the peak band");
  PeakEstimate p;
  p.index = first;
  for (std::size_t k = first; k <= last; ++k)
    if (amplitude[k](axis) > amplitude[p.index](axis)) p.index = k;
  p.amplitude = amplitude[p.index](axis);
  p.f_hz = freq_hz[p.index];
  const std::size_t k = p.index;
  if (k > first && k < last) {
    const double y0 = amplitude[k - 1](axis), y1 = amplitude[k](axis), y2 = amplitude[k + 1](axis);
    if (y0 > 0.0 && y2 > 0.0 && y1 > y0 && y1 > y2) {
      const double x = parabola_vertex(std::log(freq_hz[k - 1]), std::log(y0), std::log(freq_hz[k]), std::log(y1),
                                       std::log(freq_hz[k + 1]), std::log(y2));
      if (std::isfinite(x) && x > std::log(freq_hz[k - 1]) && x < std::log(freq_hz[k + 1])) {
        p.f_hz = std::exp(x);
        p.refined = true;
      }
    }
  }
  p.omega_rad_s = 2.0 * M_PI * p.f_hz;
  return p;
}

BetweenPointsCheck check_between_points(const ScanRecord& record, const std::vector<double>& freq_hz,
                                        const std::vector<Vec6>& amplitude, int axis,
                                        const std::optional<std::array<double, 2>>& band_hz, int top, int sub) {
  if (freq_hz.size() != amplitude.size()) throw std::invalid_argument("check_between_points: sizes differ");
  if (axis < 0 || axis >= kNumAxes) throw std::invalid_argument("check_between_points: axis index out of range");
  const double lo = band_hz ? (*band_hz)[0] : -INFINITY, hi = band_hz ? (*band_hz)[1] : INFINITY;
  const std::size_t n = freq_hz.size();
  // Local maxima of the grid amplitude inside the band, largest first.
  std::vector<std::size_t> maxima;
  for (std::size_t k = 0; k < n; ++k) {
    if (!(freq_hz[k] >= lo && freq_hz[k] <= hi)) continue;
    const double y = amplitude[k](axis);
    if ((k == 0 || y >= amplitude[k - 1](axis)) && (k + 1 == n || y >= amplitude[k + 1](axis))) maxima.push_back(k);
  }
  std::sort(maxima.begin(), maxima.end(),
            [&](std::size_t a, std::size_t b) { return amplitude[a](axis) > amplitude[b](axis); });
  if (maxima.size() > static_cast<std::size_t>(top)) maxima.resize(static_cast<std::size_t>(top));
  std::vector<double> f;  // sub points strictly inside [f_k-1, f_k] and [f_k, f_k+1], geometric spacing
  for (std::size_t k : maxima)
    for (int side = -1; side <= 1; side += 2) {
      if ((side < 0 && k == 0) || (side > 0 && k + 1 == n)) continue;
      const double a = freq_hz[k], b = freq_hz[side < 0 ? k - 1 : k + 1];
      for (int i = 1; i <= sub; ++i) {
        const double x = a * std::pow(b / a, static_cast<double>(i) / (sub + 1));
        if (x >= lo && x <= hi) f.push_back(x);
      }
    }
  BetweenPointsCheck out;
  if (f.empty()) return out;
  std::sort(f.begin(), f.end());
  f.erase(std::unique(f.begin(), f.end()), f.end());
  const std::vector<Vec6> amp = average_amplitude_at(record, f, axis);  // only `axis` is read
  for (std::size_t i = 0; i < f.size(); ++i)
    if (amp[i](axis) > out.amplitude) {
      out.amplitude = amp[i](axis);
      out.f_hz = f[i];
    }
  return out;
}

std::vector<double> region_bin_peaks_hz(const ScanRecord& record, int axis,
                                        const std::optional<std::array<double, 2>>& band_hz) {
  if (axis < 0 || axis >= kNumAxes) throw std::invalid_argument("region_bin_peaks_hz: axis index out of range");
  FftSpectrumAnalyzer analyzer;
  std::vector<double> peaks;
  for (const auto& region : record.regions) {
    const BinSpectrum s = analyzer.region_spectrum(region, axis);  // only `axis` is read
    double best = -1.0, f_best = 0.0;
    for (std::size_t b = 1; b < s.freq_hz.size(); ++b) {  // skip DC (mean removed)
      if (band_hz && (s.freq_hz[b] < (*band_hz)[0] || s.freq_hz[b] > (*band_hz)[1])) continue;
      if (s.amplitude[b](axis) > best) {
        best = s.amplitude[b](axis);
        f_best = s.freq_hz[b];
      }
    }
    peaks.push_back(f_best);
  }
  return peaks;
}

}  // namespace scantwin::designer
