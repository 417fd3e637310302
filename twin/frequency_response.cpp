#include "twin/frequency_response.h"

#include <cmath>
#include <stdexcept>

namespace scantwin {

std::vector<double> log_frequency_grid_hz(double f_lo_hz, double f_hi_hz, int n) {
  if (!(f_lo_hz > 0.0) || !(f_hi_hz > f_lo_hz) || n < 2 || !std::isfinite(f_hi_hz))
    throw std::invalid_argument("log_frequency_grid_hz: need 0 < f_lo < f_hi (finite) and n >= 2");
  std::vector<double> f(static_cast<std::size_t>(n));
  const double a = std::log10(f_lo_hz), b = std::log10(f_hi_hz);
  for (int k = 0; k < n; ++k) f[k] = std::pow(10.0, a + (b - a) * k / (n - 1));
  f.front() = f_lo_hz;
  f.back() = f_hi_hz;
  return f;
}

}  // namespace scantwin
