#include "designer/io/result_json.h"

#include "designer/core/version.h"
#include "twin/io/data_files.h"

namespace scantwin::designer {

namespace {
nlohmann::json scan_json(const SeedScan& sc, bool scanned) {
  return {{"scanned", scanned},   {"points", sc.points}, {"feasible_points", sc.feasible_points},
          {"found", sc.found},    {"rho", sc.rho},       {"eta", sc.eta},
          {"alpha_limit", sc.alpha_limit}, {"time_s", sc.time_s}};
}
}  // namespace

nlohmann::json result_to_json(const DesignResult& r) {
  io::FilterResultFile f;
  f.axis = axis_name(r.axis);
  f.filter = r.filter;
  f.alpha = r.alpha;
  f.feasible = r.feasible;
  if (r.rms_without && r.rms_with)
    for (int a = 0; a < kNumAxes; ++a) f.predicted_rms[axis_name(a)] = {(*r.rms_without)(a), (*r.rms_with)(a)};
  using nlohmann::json;
  auto opt = [](const std::optional<double>& v) { return v ? json(*v) : json(nullptr); };
  auto margins = [&](const Margins& m) {
    return json{{"gain_margin_db", opt(m.gain_margin_db)},
                {"phase_margin_deg", opt(m.phase_margin_deg)},
                {"min_circle_distance", m.min_circle_distance},
                {"min_circle_distance_f_hz", m.min_circle_distance_f_hz},
                {"modulus_margin", m.modulus_margin}};
  };
  json& x = f.extra;
  x["status"] = to_string(r.status);
  if (!r.reason.empty()) x["reason"] = r.reason;
  x["f_peak_hz"] = r.f_peak_hz;
  x["omega_given"] = r.omega_given;
  x["fft_bin_peaks_hz"] = r.bin_peaks_hz;
  x["peak_between_points"] = {{"f_hz", r.between_points.f_hz}, {"amplitude", r.between_points.amplitude}};
  x["alpha_ng"] = r.alpha_ng;
  x["alpha_bisection"] = r.alpha_bisection;
  x["alpha_plain"] = r.alpha_plain;
  x["alpha_initial"] = r.alpha_initial;
  x["alpha_bracket"] = {r.alpha_lo, r.alpha_hi};
  x["initial_point_feasible"] = r.initial_point_feasible;
  x["gershgorin"] = {{"f_c_hz", opt(r.f_c_hz)}, {"band_hz", {r.gershgorin_lo_hz, r.gershgorin_hi_hz}}};
  x["iterations"] = {{"alpha_steps", r.bisection_steps}, {"socp_total", r.ccp_iterations_total},
                     {"solver_failures", r.solver_failures}};
  json steps = json::array();
  for (const auto& s : r.steps)
    steps.push_back({{"phase", s.phase}, {"alpha", s.alpha}, {"outcome", to_string(s.outcome)}, {"rho", s.rho},
                     {"eta", s.eta}, {"ccp_iterations", s.ccp_iterations}, {"converged", s.ccp_converged}});
  x["alpha_steps"] = steps;
  json seed = scan_json(r.seed_scan, r.seed_scanned);
  seed["run"] = r.seed_run;
  seed["used"] = r.seed_used;
  seed["point_used"] = r.seed_point_used;
  seed["alpha_from_start"] = r.alpha_from_start;
  seed["narrow"] = scan_json(r.narrow_scan, r.narrow_scanned);
  seed["narrow"]["seed"] = r.narrow_seed;
  x["global_seed"] = seed;
  json active = json::array();
  for (const auto& a : r.active) active.push_back({{"constraint", a.family}, {"f_hz", a.f_hz}, {"value", a.value}});
  x["active_constraints"] = active;
  x["constraint_check"] = {{"holds", r.check.holds()},
                           {"ws_19_worst", r.check.ws_19.worst}, {"ws_19_worst_f_hz", r.check.ws_19.worst_f_hz},
                           {"circle_20_worst", r.check.circle_20.worst}, {"circle_20_worst_f_hz", r.check.circle_20.worst_f_hz},
                           {"gershgorin_21_worst", r.check.gershgorin_21.worst},
                           {"gershgorin_21_worst_f_hz", r.check.gershgorin_21.worst_f_hz},
                           {"params_22", r.check.params_22},
                           {"ws_19_violated_f_hz", r.check.ws_19.violated_f_hz},
                           {"circle_20_violated_f_hz", r.check.circle_20.violated_f_hz},
                           {"gershgorin_21_violated_f_hz", r.check.gershgorin_21.violated_f_hz},
                           {"ws_19_violated_ranges_hz", r.check.ws_19.violated_ranges_hz},
                           {"circle_20_violated_ranges_hz", r.check.circle_20.violated_ranges_hz},
                           {"gershgorin_21_violated_ranges_hz", r.check.gershgorin_21.violated_ranges_hz}};
  x["margins"] = margins(r.margins);
  x["margins_without_filter"] = margins(r.margins_plain);
  x["warnings"] = r.warnings;
  x["timings_s"] = {{"total", r.timings.total_s}, {"spectra", r.timings.spectra_s}, {"grid", r.timings.grid_s},
                    {"optimization", r.timings.optimization_s}, {"solver", r.timings.solver_s},
                    {"prediction", r.timings.prediction_s}};
  x["designer_version"] = version();
  return io::to_json(f);
}

}  // namespace scantwin::designer
