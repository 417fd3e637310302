// Test-local helpers for the designer tests: the public case (loaded once), and an INDEPENDENT evaluator of
// paper eqs. 19-22 written from the paper's formulas (own filter formula, own circle geometry, own Perron
// root by power iteration), so the tests do not check the designer against itself.
#pragma once

#include <cmath>
#include <complex>
#include <string>
#include <vector>

#include "twin/frequency_response.h"
#include "twin/io/data_files.h"
#include "twin/scan_record.h"

namespace scantwin::testing_support {

inline const std::string kCaseDir = std::string(SCANTWIN_TEST_DATA) + "/public_paperlike/";

struct PublicCase {
  PlantFrf plant;
  ControllerFrf controller;
  ScanRecord errors;
  DisturbanceSpectrum disturbance;
};

inline const PublicCase& public_case() {
  static const PublicCase c = [] {
    PublicCase p;
    p.plant = io::read_plant_csv(kCaseDir + "plant.csv");
    const io::GridCheck g{&p.plant.freq_hz, "plant.csv"};
    p.controller = io::read_controller_csv(kCaseDir + "controller.csv", g);
    p.errors = io::read_errors_csv(kCaseDir + "errors.csv");
    p.disturbance = io::read_disturbance_csv(kCaseDir + "disturbance.csv", g);
    return p;
  }();
  return c;
}

// Reference numbers of the public case (expected.json / README.md of the oracle).
inline constexpr double kAlphaStar = 0.06484914128593271;
inline constexpr double kOmegaExpected = 41.04212220959925;
inline constexpr double kRmsWithout = 98.5655659722955;
inline constexpr double kRmsWithAlphaStar = 25.4932947097097;

// Power iteration on (M + I) with Collatz-Wielandt bounds: returns the Perron root of a nonnegative M.
inline double perron_by_power_iteration(const Mat6& M, double* lower = nullptr, double* upper = nullptr) {
  const Mat6 B = M + Mat6::Identity();
  Vec6 x = Vec6::Ones();
  for (int it = 0; it < 5000; ++it) {
    x = B * x;
    x /= x.sum();
  }
  const Vec6 y = M * x;
  double lo = INFINITY, hi = 0.0;
  for (int i = 0; i < kNumAxes; ++i) {
    if (x(i) <= 0.0) continue;
    lo = std::min(lo, y(i) / x(i));
    hi = std::max(hi, y(i) / x(i));
  }
  if (lower) *lower = lo;
  if (upper) *upper = hi;
  return 0.5 * (lo + hi);
}

struct IndependentCheck {
  double worst19 = -INFINITY, worst20 = -INFINITY, worst21 = -INFINITY, worst22 = -INFINITY;
  double f19 = 0.0, f20 = 0.0;
  bool holds(double tol) const { return worst19 <= tol && worst20 <= tol && worst21 <= tol && worst22 <= tol; }
};

// Direct evaluation of eqs. 19-22 from the paper's text, for the filter on `axis` (others 1).
inline IndependentCheck independent_check(const PlantFrf& P, const ControllerFrf& C, const DisturbanceSpectrum& d,
                                          int axis, double omega, double rho, double eta, double alpha,
                                          double gm_db, double pm_deg, double beta, double band_lo, double band_hi) {
  using cd = std::complex<double>;
  // Circle through the gain-margin point -1/g and the phase-margin point -exp(-j Phi) on the unit circle,
  // centre on the real axis: (c - 1/g)^2 = (c - cos Phi)^2 + sin^2 Phi.
  const double g = std::pow(10.0, gm_db / 20.0), phi = pm_deg * M_PI / 180.0;
  const double c = (1.0 - 1.0 / (g * g)) / (2.0 * (std::cos(phi) - 1.0 / g));
  const double r = c - 1.0 / g;
  // f_c: first point where |L0| drops below 1, log-log interpolation.
  double fc = NAN;
  for (std::size_t k = 0; k + 1 < P.size(); ++k) {
    const double a0 = std::abs(P.P[k](axis, axis) * C.C[k](axis)), a1 = std::abs(P.P[k + 1](axis, axis) * C.C[k + 1](axis));
    if (a0 >= 1.0 && a1 < 1.0) {
      const double t = std::log(a0) / (std::log(a0) - std::log(a1));
      fc = std::exp(std::log(P.freq_hz[k]) + t * std::log(P.freq_hz[k + 1] / P.freq_hz[k]));
      break;
    }
  }
  IndependentCheck out;
  for (std::size_t k = 0; k < P.size(); ++k) {
    const double w = 2.0 * M_PI * P.freq_hz[k];
    const cd s(0.0, w);
    const cd F = (s * s + 2.0 * rho * omega * s + omega * omega) / (s * s + 2.0 * eta * omega * s + omega * omega);
    const cd L = P.P[k](axis, axis) * C.C[k](axis) * F;
    const double v19 = alpha * d.amplitude[k](axis) * std::abs(1.0 / (1.0 + L)) - 1.0;
    if (v19 > out.worst19) {
      out.worst19 = v19;
      out.f19 = P.freq_hz[k];
    }
    const double v20 = (r - std::abs(L + c)) / r;
    if (v20 > out.worst20) {
      out.worst20 = v20;
      out.f20 = P.freq_hz[k];
    }
    if (std::isfinite(fc) && P.freq_hz[k] >= band_lo * fc && P.freq_hz[k] < band_hi * fc) {
      Mat6 M = Mat6::Zero();
      for (int l = 0; l < kNumAxes; ++l)
        for (int m = 0; m < kNumAxes; ++m)
          if (l != m) M(l, m) = std::abs(P.P[k](l, m) / P.P[k](m, m));
      const double lambda = perron_by_power_iteration(M);
      out.worst21 = std::max(out.worst21, (lambda * std::abs(L) - std::abs(1.0 + L)) / std::abs(1.0 + L));
    }
  }
  out.worst22 = std::max({beta * eta - rho, -eta, rho - 1.0});
  return out;
}

}  // namespace scantwin::testing_support
