#include "designer/core/constraints.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "twin/peak_filter.h"

namespace scantwin::designer {

DesignGrid make_design_grid(const PlantFrf& plant, const ControllerFrf& controller,
                            const DisturbanceSpectrum& disturbance, int axis, double omega_rad_s,
                            const Options& options) {
  const std::size_t n = plant.size();
  if (axis < 0 || axis >= kNumAxes) throw std::invalid_argument("make_design_grid: axis index out of range");
  if (!(omega_rad_s > 0.0) || !std::isfinite(omega_rad_s))
    throw std::invalid_argument("make_design_grid: omega must be > 0 rad/s");
  if (n < 2 || plant.P.size() != n || controller.size() != n || controller.C.size() != n || disturbance.size() != n ||
      disturbance.amplitude.size() != n)
    throw std::invalid_argument("make_design_grid: plant, controller and disturbance need the same >= 2 points");
  DesignGrid g;
  g.axis = axis;
  g.omega_rad_s = omega_rad_s;
  g.freq_hz = plant.freq_hz;
  g.w_rad_s.resize(n);
  g.L0.resize(n);
  g.d.resize(n);
  g.lambda.assign(n, 0.0);
  g.lambda_raw.resize(n);
  std::vector<double> mag(n);
  for (std::size_t k = 0; k < n; ++k) {
    g.w_rad_s[k] = 2.0 * M_PI * g.freq_hz[k];
    g.L0[k] = plant.P[k](axis, axis) * controller.C[k](axis);
    mag[k] = std::abs(g.L0[k]);
    g.d[k] = disturbance.amplitude[k](axis);
    g.lambda_raw[k] = twin::interaction_index(plant.P[k]);
  }
  const twin::CircleCondition c = twin::circle_condition(options.margins);
  g.sigma = c.sigma;
  g.r_m = c.radius;
  g.beta = options.beta;
  g.f_c_hz = twin::first_gain_crossover_hz(g.freq_hz, mag);
  if (g.f_c_hz) {
    g.band_lo_hz = options.gershgorin_band[0] * *g.f_c_hz;
    g.band_hi_hz = options.gershgorin_band[1] * *g.f_c_hz;
    for (std::size_t k = 0; k < n; ++k)
      if (g.freq_hz[k] >= g.band_lo_hz && g.freq_hz[k] < g.band_hi_hz) g.lambda[k] = g.lambda_raw[k];
  }
  return g;
}

cdouble loop_with_filter(const DesignGrid& g, std::size_t k, double rho, double eta) {
  return g.L0[k] * peak_filter_frf(g.w_rad_s[k], PeakFilter{g.omega_rad_s, rho, eta});
}

namespace {
class FamilyAccumulator {
 public:
  FamilyAccumulator(FamilyCheck& out, const DesignGrid& g, double tol, double active_tol)
      : out_(out), g_(g), tol_(tol), active_tol_(active_tol), values_(g.size(), -INFINITY) {}
  void add(std::size_t k, double v) {
    values_[k] = v;
    if (v > out_.worst) {
      out_.worst = v;
      out_.worst_index = k;
      out_.worst_f_hz = g_.freq_hz[k];
    }
    if (v > tol_) {
      ++out_.violations;
      if (out_.violated_f_hz.size() < 8) out_.violated_f_hz.push_back(g_.freq_hz[k]);
      if (k > 0 && last_violated_ == k - 1 && !out_.violated_ranges_hz.empty())
        out_.violated_ranges_hz.back().second = g_.freq_hz[k];
      else
        out_.violated_ranges_hz.emplace_back(g_.freq_hz[k], g_.freq_hz[k]);
      last_violated_ = k;
    }
  }
  void finish() {
    const std::size_t n = values_.size();
    for (std::size_t k = 0; k < n; ++k) {
      const double v = values_[k];
      if (!(v >= -active_tol_)) continue;
      const double left = k > 0 ? values_[k - 1] : -INFINITY, right = k + 1 < n ? values_[k + 1] : -INFINITY;
      if (v >= left && v > right && out_.active.size() < 16) out_.active.emplace_back(g_.freq_hz[k], v);
    }
  }

 private:
  FamilyCheck& out_;
  const DesignGrid& g_;
  double tol_, active_tol_;
  std::vector<double> values_;
  std::size_t last_violated_ = static_cast<std::size_t>(-2);
};

std::string fmt(double v) {
  std::ostringstream s;
  s.precision(4);
  s << v;
  return s.str();
}
}  // namespace

ConstraintCheck check_loop(const DesignGrid& g, const std::vector<cdouble>& loop, double alpha, double tol,
                           double active_tol) {
  if (loop.size() != g.size()) throw std::invalid_argument("check_loop: one loop value per FRF point needed");
  ConstraintCheck c;
  c.tol = tol;
  c.ws_19.name = "ws_19";
  c.circle_20.name = "circle_20";
  c.gershgorin_21.name = "gershgorin_21";
  FamilyAccumulator a19(c.ws_19, g, tol, active_tol), a20(c.circle_20, g, tol, active_tol),
      a21(c.gershgorin_21, g, tol, active_tol);
  bool any_lambda = false;
  for (std::size_t k = 0; k < g.size(); ++k) {
    const cdouble L = loop[k];
    const double one_plus = std::abs(1.0 + L);
    if (alpha > 0.0) a19.add(k, alpha * g.d[k] / one_plus - 1.0);        // eq. 19
    a20.add(k, 1.0 - std::abs(L + g.sigma) / g.r_m);                       // eq. 20
    if (g.lambda[k] > 0.0) {                                               // eq. 21 with eq. 17
      any_lambda = true;
      a21.add(k, g.lambda[k] * std::abs(L) / one_plus - 1.0);
    }
  }
  if (alpha <= 0.0) c.ws_19.worst = -1.0;
  c.gershgorin_21.applies = any_lambda;
  if (!any_lambda) c.gershgorin_21.worst = -1.0;
  a19.finish();
  a20.finish();
  a21.finish();
  return c;
}

std::vector<cdouble> single_filter_loop(const DesignGrid& g, double rho, double eta) {
  std::vector<cdouble> L(g.size());
  for (std::size_t k = 0; k < g.size(); ++k) L[k] = loop_with_filter(g, k, rho, eta);
  return L;
}

ConstraintCheck check_constraints(const DesignGrid& g, double rho, double eta, double alpha, double tol,
                                  double active_tol) {
  ConstraintCheck c = check_loop(g, single_filter_loop(g, rho, eta), alpha, tol, active_tol);
  c.params_22 = std::max({g.beta * eta - rho, -eta, rho - 1.0});  // eq. 22
  return c;
}

std::string ConstraintCheck::violation_summary() const {
  std::string s;
  auto add = [&](const FamilyCheck& f, const char* label) {
    if (f.violations == 0) return;
    if (!s.empty()) s += "; ";
    s += std::string(label) + " violated at " + std::to_string(f.violations) + " FRF point(s) (";
    for (std::size_t i = 0; i < f.violated_ranges_hz.size() && i < 4; ++i) {
      const auto& [a, b] = f.violated_ranges_hz[i];
      s += (i ? ", " : "") + (a == b ? fmt(a) : fmt(a) + "-" + fmt(b)) + " Hz";
    }
    if (f.violated_ranges_hz.size() > 4) s += ", ...";
    s += "), worst " + fmt(f.worst) + " at " + fmt(f.worst_f_hz) + " Hz";
  };
  add(ws_19, "eq. 19 |S W_S| <= 1");
  add(circle_20, "eq. 20 circle condition");
  add(gershgorin_21, "eq. 21 Gershgorin band");
  if (params_22 > tol) {
    if (!s.empty()) s += "; ";
    s += "eq. 22 0 <= beta eta <= rho <= 1 violated by " + fmt(params_22);
  }
  return s.empty() ? "all constraints hold" : s;
}

double alpha_limit_of(const DesignGrid& g, const std::vector<cdouble>& loop) {
  double a = INFINITY;
  for (std::size_t k = 0; k < g.size(); ++k)
    if (g.d[k] > 0.0) a = std::min(a, std::abs(1.0 + loop[k]) / g.d[k]);
  return a;
}

double alpha_limit(const DesignGrid& g, double rho, double eta) {
  double a = INFINITY;
  for (std::size_t k = 0; k < g.size(); ++k)
    if (g.d[k] > 0.0) a = std::min(a, std::abs(1.0 + loop_with_filter(g, k, rho, eta)) / g.d[k]);
  return a;
}

Margins loop_margins(const DesignGrid& g, double rho, double eta) {
  return loop_margins_of(g, single_filter_loop(g, rho, eta));
}

Margins loop_margins_of(const DesignGrid& g, const std::vector<cdouble>& loop) {
  if (loop.size() != g.size()) throw std::invalid_argument("loop_margins_of: one loop value per FRF point needed");
  Margins m;
  m.min_circle_distance = INFINITY;
  m.modulus_margin = INFINITY;
  cdouble prev{};
  for (std::size_t k = 0; k < g.size(); ++k) {
    const cdouble L = loop[k];
    const double dist = std::abs(L + g.sigma) - g.r_m;
    if (dist < m.min_circle_distance) {
      m.min_circle_distance = dist;
      m.min_circle_distance_f_hz = g.freq_hz[k];
    }
    m.modulus_margin = std::min(m.modulus_margin, std::abs(1.0 + L));
    if (k > 0) {
      // Phase crossover: Im L changes sign on the negative real axis (linear interpolation in the plane).
      if ((prev.imag() <= 0.0) != (L.imag() <= 0.0)) {
        const double t = prev.imag() / (prev.imag() - L.imag());
        const double re = prev.real() + t * (L.real() - prev.real());
        if (re < 0.0 && re > -1.0) {
          const double gm = -20.0 * std::log10(-re);
          if (!m.gain_margin_db || gm < *m.gain_margin_db) m.gain_margin_db = gm;
        }
      }
      // Gain crossover: |L| crosses 1 (interpolation in log|L|).
      const double a0 = std::abs(prev), a1 = std::abs(L);
      if ((a0 >= 1.0) != (a1 >= 1.0)) {
        const double y0 = std::log(a0), y1 = std::log(a1);
        const double t = y0 / (y0 - y1);
        const cdouble Lc = prev + t * (L - prev);
        const double pm = 180.0 - std::abs(std::arg(Lc)) * 180.0 / M_PI;
        if (!m.phase_margin_deg || pm < *m.phase_margin_deg) m.phase_margin_deg = pm;
      }
    }
    prev = L;
  }
  return m;
}

}  // namespace scantwin::designer
