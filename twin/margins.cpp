#include "twin/margins.h"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace scantwin::twin {

namespace {
constexpr double kPi = 3.14159265358979323846;
double wrap_pi(double a) {  // to (-pi, pi]
  a = std::remainder(a, 2.0 * kPi);
  if (a <= -kPi) a += 2.0 * kPi;
  return a;
}
}  // namespace

CircleCondition circle_condition_from_ratio(double g, double pm_deg) {
  if (!std::isfinite(g) || !(g > 1.0)) throw std::invalid_argument("circle_condition: gain margin g_m must be a finite ratio > 1");
  if (!std::isfinite(pm_deg) || !(pm_deg > 0.0) || !(pm_deg < 90.0))
    throw std::invalid_argument("circle_condition: phase margin must lie in (0, 90) deg");
  const double cp = std::cos(pm_deg * kPi / 180.0);
  const double den = 2.0 * g * (g * cp - 1.0);
  if (!(g * cp - 1.0 > 0.0))
    throw std::invalid_argument("circle_condition: needs g_m cos(Phi_m) > 1 (no circle through -1/g_m and e^{j(Phi_m - 180)})");
  CircleCondition c;
  c.sigma = (g * g - 1.0) / den;                                     // eq. (14)
  c.radius = ((g - 1.0) * (g - 1.0) + 2.0 * g * (1.0 - cp)) / den;   // eq. (15)
  return c;
}

CircleCondition circle_condition(const MarginSpec& margins) {
  if (!std::isfinite(margins.gm_db)) throw std::invalid_argument("circle_condition: gain margin must be finite (dB)");
  return circle_condition_from_ratio(std::pow(10.0, margins.gm_db / 20.0), margins.pm_deg);
}

Mat6 interaction_matrix(const Mat6c& P) {
  Mat6 M = Mat6::Zero();
  for (int m = 0; m < kNumAxes; ++m) {
    const double pmm = std::abs(P(m, m));
    if (!(pmm > 0.0)) throw std::invalid_argument("interaction_matrix: diagonal element P_mm is zero");
    for (int l = 0; l < kNumAxes; ++l)
      if (l != m) M(l, m) = std::abs(P(l, m)) / pmm;  // eq. 16
  }
  return M;
}

double perron_root(const Mat6& M) {
  if ((M.array() < 0.0).any()) throw std::invalid_argument("perron_root: matrix must be nonnegative");
  Eigen::EigenSolver<Mat6> es(M, /*computeEigenvectors=*/false);
  if (es.info() != Eigen::Success) throw std::logic_error("perron_root: eigenvalue iteration did not converge");
  double r = 0.0;
  for (int i = 0; i < kNumAxes; ++i) r = std::max(r, std::abs(es.eigenvalues()(i)));
  return r;
}

double interaction_index(const Mat6c& P) { return perron_root(interaction_matrix(P)); }

std::optional<double> first_gain_crossover_hz(const std::vector<double>& f, const std::vector<double>& mag) {
  if (f.size() != mag.size()) throw std::invalid_argument("first_gain_crossover_hz: size mismatch");
  for (std::size_t k = 0; k + 1 < f.size(); ++k) {
    if (mag[k] >= 1.0 && mag[k + 1] < 1.0) {
      const double y0 = std::log(mag[k]), y1 = std::log(mag[k + 1]);
      const double t = (y0 == y1) ? 0.0 : y0 / (y0 - y1);
      return std::exp(std::log(f[k]) + t * (std::log(f[k + 1]) - std::log(f[k])));
    }
  }
  return std::nullopt;
}

LoopMargins loop_margins(const std::vector<double>& f, const std::vector<std::complex<double>>& L) {
  if (f.size() != L.size() || f.size() < 2) throw std::invalid_argument("loop_margins: need >= 2 points and as many L as f");
  for (std::size_t k = 0; k < f.size(); ++k) {
    if (!std::isfinite(f[k]) || !(f[k] > 0.0)) throw std::invalid_argument("loop_margins: frequencies must be finite and > 0");
    if (k > 0 && !(f[k] > f[k - 1])) throw std::invalid_argument("loop_margins: frequencies must be strictly increasing");
    if (!std::isfinite(L[k].real()) || !std::isfinite(L[k].imag()) || L[k] == 0.0)
      throw std::invalid_argument("loop_margins: L must be finite and nonzero");
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  LoopMargins m;
  m.crossover_hz = nan;
  m.gain_margin_db = inf;
  m.gain_margin_hz = nan;
  m.lower_gain_margin_db = -inf;
  m.phase_margin_deg = inf;
  m.phase_margin_hz = nan;
  m.min_distance_to_minus1 = inf;
  for (std::size_t k = 0; k < f.size(); ++k) m.min_distance_to_minus1 = std::min(m.min_distance_to_minus1, std::abs(1.0 + L[k]));
  for (std::size_t k = 0; k + 1 < f.size(); ++k) {
    const double lf0 = std::log(f[k]), lf1 = std::log(f[k + 1]);
    const double lm0 = std::log(std::abs(L[k])), lm1 = std::log(std::abs(L[k + 1]));
    // gain crossover: log|L| crosses 0 (the left point counts when exactly on it)
    if ((lm0 > 0.0) != (lm1 > 0.0)) {
      const double t = lm0 / (lm0 - lm1);
      const double fc = std::exp(lf0 + t * (lf1 - lf0));
      const double ph0 = std::arg(L[k]);
      const double ph = ph0 + t * wrap_pi(std::arg(L[k + 1]) - ph0);
      const double pm = wrap_pi(ph + kPi) * 180.0 / kPi;
      m.gain_crossovers_hz.push_back(fc);
      if (pm < m.phase_margin_deg) {
        m.phase_margin_deg = pm;
        m.phase_margin_hz = fc;
      }
    }
    // phase crossover: arg(-L) crosses 0 (L crosses the negative real axis)
    const double a0 = std::arg(-L[k]), a1 = std::arg(-L[k + 1]);
    if ((a0 > 0.0) != (a1 > 0.0) && std::abs(a0 - a1) < kPi) {
      const double t = a0 / (a0 - a1);
      const double fp = std::exp(lf0 + t * (lf1 - lf0));
      const double mag_db = 20.0 / std::log(10.0) * (lm0 + t * (lm1 - lm0));
      m.phase_crossovers_hz.push_back(fp);
      const double gm = -mag_db;
      if (gm > 0.0) {
        if (gm < m.gain_margin_db) {
          m.gain_margin_db = gm;
          m.gain_margin_hz = fp;
        }
      } else if (gm > m.lower_gain_margin_db) {
        m.lower_gain_margin_db = gm;
      }
    }
  }
  if (!m.gain_crossovers_hz.empty()) m.crossover_hz = m.gain_crossovers_hz.front();
  if (m.gain_crossovers_hz.empty()) m.phase_margin_deg = nan;
  return m;
}

double circle_distance(const std::vector<std::complex<double>>& L, const CircleCondition& c) {
  if (L.empty()) throw std::invalid_argument("circle_distance: empty L");
  double d = std::numeric_limits<double>::infinity();
  for (const auto& l : L) d = std::min(d, std::abs(l + c.sigma) - c.radius);
  return d;
}

}  // namespace scantwin::twin
