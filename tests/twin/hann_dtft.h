// Test helper: Hann-windowed DTFT amplitude at one frequency (a sine of amplitude A reads A),
// evaluated by direct summation with a rotating phasor — an independent reference spectrum.
#pragma once

#include <cmath>
#include <complex>
#include <cstddef>

namespace scantwin::test {

// x: n samples at fs (Hz); mean NOT removed (callers remove it when needed).
template <class Vec>
double hann_dtft_amplitude(const Vec& x, std::size_t n, double fs, double f) {
  constexpr double kPi = 3.14159265358979323846;
  std::complex<double> acc = 0, z = 1.0;
  const std::complex<double> step = std::exp(std::complex<double>(0, -2 * kPi * f / fs));
  double sw = 0;
  for (std::size_t i = 0; i < n; ++i, z *= step) {
    const double w = 0.5 - 0.5 * std::cos(2 * kPi * static_cast<double>(i) / static_cast<double>(n - 1));
    sw += w;
    acc += w * x[i] * z;
  }
  return 2 * std::abs(acc) / sw;
}

}  // namespace scantwin::test
