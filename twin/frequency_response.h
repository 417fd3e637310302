// Frequency response data: the shared currency between twin, designer and files.
#pragma once

#include <Eigen/Dense>
#include <complex>
#include <vector>

#include "twin/axes.h"

namespace scantwin {

using cdouble = std::complex<double>;
using Mat6c = Eigen::Matrix<cdouble, kNumAxes, kNumAxes>;
using Vec6c = Eigen::Matrix<cdouble, kNumAxes, 1>;
using Vec6 = Eigen::Matrix<double, kNumAxes, 1>;
using Mat6 = Eigen::Matrix<double, kNumAxes, kNumAxes>;

// Plant P(j w_k): 6x6, P[k](out, in), outputs in count, inputs in N or N m.
// Relative tolerance for "same frequency points" (controller / disturbance vs plant), data-formats.md.
inline constexpr double kGridRelativeTolerance = 1e-9;

struct PlantFrf {
  std::vector<double> freq_hz;  // strictly increasing, > 0
  std::vector<Mat6c> P;         // one matrix per frequency point
  std::vector<Mat6> coherence;  // optional (empty for analytic data), in [0, 1]
  std::size_t size() const { return freq_hz.size(); }
};

// Diagonal controller C(j w_k): C_l per axis, in N/count (or N m/count).
struct ControllerFrf {
  std::vector<double> freq_hz;
  std::vector<Vec6c> C;
  std::size_t size() const { return freq_hz.size(); }
};

// Amplitude spectrum |d_l(j w_k)| of the output disturbance (count), per axis.
struct DisturbanceSpectrum {
  std::vector<double> freq_hz;
  std::vector<Vec6> amplitude;
  std::size_t size() const { return freq_hz.size(); }
};

// The paper's grid (section 4.2): n points, log-spaced from f_lo to f_hi (Hz).
std::vector<double> log_frequency_grid_hz(double f_lo_hz = 1.0, double f_hi_hz = 500.0,
                                          int n = 1000);

}  // namespace scantwin
