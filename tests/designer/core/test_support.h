// Test-local helpers for the designer tests: the public case (loaded once), and an INDEPENDENT evaluator of
// paper eqs. 19-22 written from the paper's formulas (own filter formula, own circle geometry, own Perron
// root by power iteration), so the tests do not check the designer against itself.
#pragma once

#include <algorithm>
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
  double alpha_bound = INFINITY;  // min_k |1 + L_k| / |d_k| over d_k > 0 (eq. 19 is linear in alpha)
  bool holds(double tol) const { return worst19 <= tol && worst20 <= tol && worst21 <= tol && worst22 <= tol; }
};

// Direct evaluation of eqs. 19-22 from the paper's text, for the filter on `axis` (others 1). The
// per-frequency quantities that do not depend on the filter (circle, f_c, the Perron roots in the band)
// are computed once, so that many filters can be evaluated on one grid.
class IndependentEvaluator {
 public:
  IndependentEvaluator(const PlantFrf& P, const ControllerFrf& C, const DisturbanceSpectrum& d, int axis, double omega,
                       double gm_db, double pm_deg, double beta, double band_lo, double band_hi)
      : P_(P), C_(C), d_(d), axis_(axis), omega_(omega), beta_(beta), lambda_(P.size(), 0.0), in_band_(P.size(), false) {
    // Circle through the gain-margin point -1/g and the phase-margin point -exp(-j Phi) on the unit circle,
    // centre on the real axis: (c - 1/g)^2 = (c - cos Phi)^2 + sin^2 Phi.
    const double g = std::pow(10.0, gm_db / 20.0), phi = pm_deg * M_PI / 180.0;
    c_ = (1.0 - 1.0 / (g * g)) / (2.0 * (std::cos(phi) - 1.0 / g));
    r_ = c_ - 1.0 / g;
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
    fc_ = fc;
    for (std::size_t k = 0; k < P.size(); ++k) {
      if (!(std::isfinite(fc) && P.freq_hz[k] >= band_lo * fc && P.freq_hz[k] < band_hi * fc)) continue;
      Mat6 M = Mat6::Zero();
      for (int l = 0; l < kNumAxes; ++l)
        for (int m = 0; m < kNumAxes; ++m)
          if (l != m) M(l, m) = std::abs(P.P[k](l, m) / P.P[k](m, m));
      lambda_[k] = perron_by_power_iteration(M);
      in_band_[k] = true;
    }
  }
  double f_c_hz() const { return fc_; }

  IndependentCheck check(double rho, double eta, double alpha) const {
    using cd = std::complex<double>;
    IndependentCheck out = check_with(
        [&](double w) {
          const cd s(0.0, w);
          return (s * s + 2.0 * rho * omega_ * s + omega_ * omega_) / (s * s + 2.0 * eta * omega_ * s + omega_ * omega_);
        },
        alpha);
    out.worst22 = std::max({beta_ * eta - rho, -eta, rho - 1.0});
    return out;
  }

  // Eqs. 19-21 with any filter F(j w) (w in rad/s) on the axis, e.g. a cascade; worst22 left -inf.
  template <class FilterFrf>
  IndependentCheck check_with(const FilterFrf& filter, double alpha) const {
    IndependentCheck out;
    for (std::size_t k = 0; k < P_.size(); ++k) {
      const double w = 2.0 * M_PI * P_.freq_hz[k];
      const std::complex<double> L = P_.P[k](axis_, axis_) * C_.C[k](axis_) * filter(w);
      const double v19 = alpha * d_.amplitude[k](axis_) * std::abs(1.0 / (1.0 + L)) - 1.0;
      if (v19 > out.worst19) {
        out.worst19 = v19;
        out.f19 = P_.freq_hz[k];
      }
      if (d_.amplitude[k](axis_) > 0.0) out.alpha_bound = std::min(out.alpha_bound, std::abs(1.0 + L) / d_.amplitude[k](axis_));
      const double v20 = (r_ - std::abs(L + c_)) / r_;
      if (v20 > out.worst20) {
        out.worst20 = v20;
        out.f20 = P_.freq_hz[k];
      }
      if (in_band_[k])
        out.worst21 = std::max(out.worst21, (lambda_[k] * std::abs(L) - std::abs(1.0 + L)) / std::abs(1.0 + L));
    }
    return out;
  }

 private:
  const PlantFrf& P_;
  const ControllerFrf& C_;
  const DisturbanceSpectrum& d_;
  int axis_;
  double omega_, beta_, c_ = 0.0, r_ = 0.0, fc_ = NAN;
  std::vector<double> lambda_;
  std::vector<bool> in_band_;
};

inline IndependentCheck independent_check(const PlantFrf& P, const ControllerFrf& C, const DisturbanceSpectrum& d,
                                          int axis, double omega, double rho, double eta, double alpha,
                                          double gm_db, double pm_deg, double beta, double band_lo, double band_hi) {
  return IndependentEvaluator(P, C, d, axis, omega, gm_db, pm_deg, beta, band_lo, band_hi).check(rho, eta, alpha);
}

}  // namespace scantwin::testing_support
