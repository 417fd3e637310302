#include "stage_sim/node/node_filter_check.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "twin/format.h"
#include "twin/margins.h"
#include "twin/peak_filter.h"
#include "twin/peak_filter_section.h"
#include "twin/scenario.h"

namespace scantwin::stage_sim {

void FilterSafetyOptions::validate() const {
  if (!(std::isfinite(margins.gm_db) && margins.gm_db > 0.0)) throw std::invalid_argument("gm_db must be > 0 dB");
  if (!(std::isfinite(margins.pm_deg) && margins.pm_deg > 0.0 && margins.pm_deg < 90.0))
    throw std::invalid_argument("pm_deg must be in (0, 90) degrees");
  if (!(gershgorin_band[0] > 0.0 && gershgorin_band[0] < gershgorin_band[1]))
    throw std::invalid_argument("gershgorin_band must satisfy 0 < band[0] < band[1]");
  if (!(circle_tolerance >= 0.0 && circle_tolerance < 0.1))
    throw std::invalid_argument("circle_tolerance must be in [0, 0.1)");
  nyquist.validate();
  if (!(std::isfinite(spectral_margin) && spectral_margin > 0.0 && spectral_margin < 0.01))
    throw std::invalid_argument("spectral_margin must be in (0, 0.01)");
}

namespace {

std::string fmt(double v) { return format_g(v, 4); }

// Reason for rejecting one peak filter on its own, or empty.
std::string filter_problem(const PeakFilter& p, double w_lo, double w_hi, double w_nyq) {
  if (!std::isfinite(p.omega_rad_s) || !std::isfinite(p.rho) || !std::isfinite(p.eta))
    return "non-finite coefficient (omega " + fmt(p.omega_rad_s) + ", rho " + fmt(p.rho) + ", eta " + fmt(p.eta) + ")";
  if (!(p.eta > 0.0))
    return "eta = " + fmt(p.eta) + " <= 0: poles not in the open left half-plane (unstable filter)";
  if (!(p.eta < p.rho)) return "eta = " + fmt(p.eta) + " >= rho = " + fmt(p.rho) + ": not a peak filter (eq. 22)";
  if (!(p.rho <= 1.0)) {
    std::ostringstream s;
    s.precision(17);
    s << "rho = " << p.rho << " > 1 (eq. 22)";  // all digits: it may be 1 + 1e-10
    return s.str();
  }
  if (!(p.omega_rad_s < w_nyq))
    return "omega = " + fmt(p.omega_rad_s) + " rad/s at or above the servo's Nyquist frequency " + fmt(w_nyq) + " rad/s";
  if (!(p.omega_rad_s >= w_lo && p.omega_rad_s <= w_hi))
    return "omega = " + fmt(p.omega_rad_s) + " rad/s outside the identified FRF band [" + fmt(w_lo) + ", " +
           fmt(w_hi) + "] rad/s";
  return {};
}

std::string encirclement_text(const twin::WindingCount& w) {
  const int u = w.unstable_poles_added();
  return "winds " + std::to_string(w.encirclement_change) + " times around the origin against the loop without filters: " +
         std::to_string(std::abs(u)) + " closed-loop pole(s) " + (u > 0 ? "moved outside" : "moved inside") +
         " the unit circle";
}

// Largest w_p / w_z (or w_z / w_p) of a lead/lag the twin accepts: its gain change w_p / w_z acts
// above the FRF grid too, where nothing is checked (the designer's default bound is 3).
constexpr double kMaxLeadLagRatio = 10.0;

// Reason for rejecting an axis' lead/lag on its own, or empty (issue 20).
std::string lead_lag_problem(const LeadLag& c, double w_lo, double w_hi, double w_nyq) {
  if (!std::isfinite(c.w_z_rad_s) || !std::isfinite(c.w_p_rad_s) || !(c.w_z_rad_s > 0.0) || !(c.w_p_rad_s > 0.0))
    return "lead/lag w_z = " + fmt(c.w_z_rad_s) + ", w_p = " + fmt(c.w_p_rad_s) + " rad/s must be finite and > 0";
  if (c.kind != LeadLag::kind_of(c.w_z_rad_s, c.w_p_rad_s))
    return std::string("compensator says ") + to_string(c.kind) + " but w_z = " + fmt(c.w_z_rad_s) + ", w_p = " +
           fmt(c.w_p_rad_s) + " rad/s make it a " + to_string(LeadLag::kind_of(c.w_z_rad_s, c.w_p_rad_s));
  const double ratio = std::max(c.w_p_rad_s / c.w_z_rad_s, c.w_z_rad_s / c.w_p_rad_s);
  if (!(ratio <= kMaxLeadLagRatio))
    return "lead/lag w_p / w_z = " + fmt(c.w_p_rad_s / c.w_z_rad_s) + " beyond 1/" + fmt(kMaxLeadLagRatio) + ".." +
           fmt(kMaxLeadLagRatio);
  for (double w : {c.w_z_rad_s, c.w_p_rad_s}) {
    if (!(w < w_nyq))
      return "lead/lag corner " + fmt(w) + " rad/s at or above the servo's Nyquist frequency " + fmt(w_nyq) + " rad/s";
    if (!(w >= w_lo && w <= w_hi))
      return "lead/lag corner " + fmt(w) + " rad/s outside the identified FRF band [" + fmt(w_lo) + ", " + fmt(w_hi) +
             "] rad/s";
  }
  return {};
}

}  // namespace

twin::FilterChain axis_filter_chain(const net::AxisFiltersMsg& axis, double Ts) {
  twin::FilterChain chain;
  for (const PeakFilter& p : axis.filters) chain.push_back(twin::peak_filter_section_model(p, Ts));
  if (axis.compensator) chain.push_back(twin::lead_lag_section_model(*axis.compensator, Ts));
  return chain;
}

cdouble axis_filter_response(const net::AxisFiltersMsg& axis, double Ts, double w_rad_s) {
  return twin::filter_chain_frf(axis_filter_chain(axis, Ts), w_rad_s, Ts);
}

std::string FilterCheckResult::figures() const {
  std::ostringstream s;
  s << "MIMO: " << mimo.summary();
  for (int l = 0; l < kNumAxes; ++l)
    if (axes[l].filtered) s << "; " << axis_name(l) << ": " << axes[l].siso.summary();
  if (model_checked)
    s << "; model: " << model.states << " states, spectral radius " << format_g(model.spectral_radius, 10)
      << " (slowest mode " << format_g(model.slowest_f_hz, 4) << " Hz, decay " << format_g(model.slowest_decay_per_s, 4)
      << " 1/s)";
  return s.str();
}

std::string sender_rejection(const net::SampleSender& s) {
  if (!s.secure) return {};  // --insecure or in-process: the explicit opt-out, nobody is authenticated
  if (!s.authenticated) return "not an authenticated participant (DDS-Security is on)";
  if (s.role() != kFilterSenderRole)
    return "identity '" + s.subject + "' is not a designer identity (CN=" + kFilterSenderRole + ")";
  return {};
}

std::string describe_sender(const net::FilterSetMsg& set) {
  return "'" + set.designer + "' (" + set.sender.describe() + ")";
}

FilterCheckResult check_filter_set(const net::FilterSetMsg& set, const PlantFrf& plant,
                                   const ControllerFrf& controller, double control_period_s,
                                   const FilterSafetyOptions& o, const twin::Scenario& model) {
  o.validate();
  if (!(std::isfinite(control_period_s) && control_period_s > 0.0))
    throw std::invalid_argument("check_filter_set: control_period_s must be > 0");
  if (std::abs(model.control_period_s() - control_period_s) > 1e-12 * control_period_s)
    throw std::invalid_argument("check_filter_set: the model's control period differs from control_period_s");
  const std::size_t K = plant.size();
  if (K < 2 || plant.P.size() != K || controller.size() != K || controller.C.size() != K)
    throw std::invalid_argument("check_filter_set: plant and controller FRF must have the same >= 2 points");
  FilterCheckResult r;
  const std::string id = "filter set " + std::to_string(set.design_id) + " from " + describe_sender(set) + ": ";
  if (const std::string why = sender_rejection(set.sender); !why.empty()) {
    r.reason = id + why;
    return r;
  }
  if (set.design_id == 0) {
    r.reason = id + "design id 0 is reserved for 'no filter'";
    return r;
  }
  const double w_lo = 2.0 * M_PI * plant.freq_hz.front(), w_hi = 2.0 * M_PI * plant.freq_hz.back();
  const double w_nyq = M_PI / control_period_s;
  // 1, 2: each filter on its own.
  for (int l = 0; l < kNumAxes; ++l) {
    const auto& fl = set.axes[l].filters;
    if (fl.size() > net::kMaxFiltersPerAxis) {
      r.reason = id + "axis " + axis_name(l) + ": " + std::to_string(fl.size()) + " filters (at most " +
                 std::to_string(net::kMaxFiltersPerAxis) + ")";
      return r;
    }
    for (std::size_t i = 0; i < fl.size(); ++i) {
      const std::string p = filter_problem(fl[i], w_lo, w_hi, w_nyq);
      if (!p.empty()) {
        r.reason = id + "axis " + axis_name(l) + " filter " + std::to_string(i + 1) + ": " + p;
        return r;
      }
    }
    if (const auto& c = set.axes[l].compensator) {
      if (const std::string p = lead_lag_problem(*c, w_lo, w_hi, w_nyq); !p.empty()) {
        r.reason = id + "axis " + axis_name(l) + ": " + p;
        return r;
      }
    }
  }
  // 5: the whole set is stable (before 3, 4: an unstable set is rejected for that).
  std::array<twin::FilterChain, kNumAxes> chains;
  bool any = false;
  for (int l = 0; l < kNumAxes; ++l) {
    chains[l] = axis_filter_chain(set.axes[l], control_period_s);
    any = any || !chains[l].empty();
  }
  r.mimo.resolved = !any;  // nothing to count without filters
  if (any) {
    // 5a on the FRF: MIMO, then each filtered axis alone.
    std::vector<Mat6c> L0(K);
    for (std::size_t k = 0; k < K; ++k) L0[k] = plant.P[k] * controller.C[k].asDiagonal();
    r.mimo = twin::mimo_winding_change(plant.freq_hz, L0, chains, control_period_s, o.nyquist);
    if (!r.mimo.resolved) {
      r.reason = id + "stability not verifiable on the twin's FRF (generalized Nyquist): " + r.mimo.problem;
      return r;
    }
    if (r.mimo.encirclement_change != 0) {
      r.reason = id + "unstable: det(I + P C F) on the twin's FRF (generalized Nyquist) " + encirclement_text(r.mimo);
      return r;
    }
    for (int l = 0; l < kNumAxes; ++l) {
      if (chains[l].empty()) continue;
      std::vector<cdouble> Ll(K);
      for (std::size_t k = 0; k < K; ++k) Ll[k] = L0[k](l, l);
      AxisCheck& a = r.axes[l];
      a.siso = twin::siso_winding_change(plant.freq_hz, Ll, chains[l], control_period_s, o.nyquist);
      if (!a.siso.resolved) {
        r.reason = id + "axis " + axis_name(l) + ": stability not verifiable on the twin's FRF (Nyquist): " + a.siso.problem;
        return r;
      }
      if (a.siso.encirclement_change != 0) {
        r.reason = id + "axis " + axis_name(l) + ": unstable on its own: 1 + P_ll C_l F_l on the twin's FRF (Nyquist) " +
                   encirclement_text(a.siso);
        return r;
      }
    }
    // 5b on the model.
    r.model = twin::closed_loop_stability(model, chains);
    r.model_checked = true;
    if (!(r.model.spectral_radius < 1.0 - o.spectral_margin)) {
      r.reason = id + "unstable on the twin's model: the closed loop with the set has spectral radius " +
                 format_g(r.model.spectral_radius, 10) + " (>= 1 - " + fmt(o.spectral_margin) + "), its slowest mode at " +
                 fmt(r.model.slowest_f_hz) + " Hz";
      return r;
    }
  }
  // 3, 4: the loops with the filters, on the twin's FRF.
  const twin::CircleCondition circle = twin::circle_condition(o.margins);
  std::vector<double> lambda(K);
  bool lambda_done = false;
  for (int l = 0; l < kNumAxes; ++l) {
    const auto& fl = set.axes[l].filters;
    const auto& comp = set.axes[l].compensator;
    AxisCheck& a = r.axes[l];
    if (fl.empty() && !comp) continue;
    a.filtered = true;
    if (!lambda_done) {
      for (std::size_t k = 0; k < K; ++k) lambda[k] = twin::interaction_index(plant.P[k]);
      lambda_done = true;
    }
    std::vector<double> mag0(K);
    std::vector<cdouble> L(K);
    for (std::size_t k = 0; k < K; ++k) {
      const cdouble L0 = plant.P[k](l, l) * controller.C[k](l);
      mag0[k] = std::abs(L0);
      L[k] = L0 * twin::filter_chain_frf(chains[l], 2.0 * M_PI * plant.freq_hz[k], control_period_s);
    }
    a.crossover_hz = twin::first_gain_crossover_hz(plant.freq_hz, mag0).value_or(0.0);
    a.min_circle_distance = INFINITY;
    a.min_gershgorin_slack = INFINITY;
    for (std::size_t k = 0; k < K; ++k) {
      if (!std::isfinite(L[k].real()) || !std::isfinite(L[k].imag())) {
        r.reason = id + "axis " + axis_name(l) + ": non-finite loop response at " + fmt(plant.freq_hz[k]) + " Hz";
        return r;
      }
      const double dc = std::abs(L[k] + circle.sigma) - circle.radius;
      if (dc < a.min_circle_distance) {
        a.min_circle_distance = dc;
        a.min_circle_distance_f_hz = plant.freq_hz[k];
      }
      const double f = plant.freq_hz[k];
      if (a.crossover_hz > 0.0 && f >= o.gershgorin_band[0] * a.crossover_hz &&
          f < o.gershgorin_band[1] * a.crossover_hz) {
        const double slack = std::abs(1.0 + L[k]) - lambda[k] * std::abs(L[k]);
        if (slack < a.min_gershgorin_slack) {
          a.min_gershgorin_slack = slack;
          a.min_gershgorin_slack_f_hz = f;
        }
      }
    }
    if (a.min_circle_distance < -o.circle_tolerance * circle.radius) {
      r.reason = id + "axis " + axis_name(l) + ": loop enters the " + fmt(o.margins.gm_db) + " dB / " + fmt(o.margins.pm_deg) +
                 " deg margin circle (eq. 20) at " + fmt(a.min_circle_distance_f_hz) + " Hz (|L + sigma| - r_m = " +
                 fmt(a.min_circle_distance) + ")";
      return r;
    }
    if (a.crossover_hz > 0.0 && !(a.min_gershgorin_slack > 0.0)) {
      r.reason = id + "axis " + axis_name(l) + ": Gershgorin band covers -1 (eq. 21) at " +
                 fmt(a.min_gershgorin_slack_f_hz) + " Hz (|1 + L| - lambda |L| = " + fmt(a.min_gershgorin_slack) + ")";
      return r;
    }
  }
  r.accepted = true;
  return r;
}

}  // namespace scantwin::stage_sim
