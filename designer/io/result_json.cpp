#include "designer/io/result_json.h"

#include "designer/core/version.h"
#include "twin/io/data_files.h"

namespace scantwin::designer {

namespace {
nlohmann::json scan_json(const SeedScan& sc) {
  return {{"scanned", sc.scanned},   {"points", sc.points}, {"feasible_points", sc.feasible_points},
          {"found", sc.found},    {"rho", sc.rho},       {"eta", sc.eta},
          {"alpha_limit", sc.alpha_limit}, {"time_s", sc.time_s}};
}
}  // namespace

nlohmann::json cascade_sections_json(const Cascade& c) {
  nlohmann::json list = nlohmann::json::array();
  for (const FilterSection& s : c) {
    if (s.kind == FilterSection::Kind::Peak)
      list.push_back({{"kind", "peak"}, {"omega_rad_s", s.omega_rad_s}, {"rho", s.rho}, {"eta", s.eta},
                      {"line_omega_rad_s", s.line_omega_rad_s}});
    else
      list.push_back({{"kind", "lead"}, {"w_z_rad_s", s.w_z_rad_s}, {"w_p_rad_s", s.w_p_rad_s}});
  }
  return list;
}

nlohmann::json cascade_design_json(const CascadeSummary& c) {
  nlohmann::json stages = nlohmann::json::array();
  for (const CascadeStage& st : c.stages)
    stages.push_back({{"what", st.what}, {"alpha", st.alpha}, {"sections", st.sections}});
  return {{"alpha", c.alpha},          {"alpha_single", c.alpha_single}, {"stages", stages},
          {"sweeps", c.sweeps},        {"socps", c.socps},               {"accepted_iterates", c.accepted},
          {"solver_failures", c.solver_failures}, {"seed_points", c.seed_points}, {"seeds_used", c.seeds_used},
          {"notes", c.notes},          {"time_s", c.time_s}};
}

nlohmann::json result_to_json(const DesignResult& r) {
  io::FilterResultFile f;
  f.axis = axis_name(r.axis);
  f.filter = r.filter;
  f.alpha = r.alpha.value;
  f.feasible = r.feasible();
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
  x["f_peak_hz"] = r.peak.f_hz;
  x["omega_given"] = r.peak.given;
  x["fft_bin_peaks_hz"] = r.peak.bin_peaks_hz;
  x["peak_between_points"] = {{"f_hz", r.peak.between_points.f_hz}, {"amplitude", r.peak.between_points.amplitude}};
  x["alpha_ng"] = r.alpha.ng;
  x["alpha_bisection"] = r.alpha.bisection;
  x["alpha_plain"] = r.alpha.plain;
  x["alpha_initial"] = r.alpha.initial;
  x["alpha_bracket"] = {r.alpha.lo, r.alpha.hi};
  x["initial_point_feasible"] = r.initial_point.feasible;
  x["gershgorin"] = {{"f_c_hz", opt(r.gershgorin.f_c_hz)}, {"band_hz", {r.gershgorin.lo_hz, r.gershgorin.hi_hz}}};
  x["iterations"] = {{"alpha_steps", r.iterations.alpha_steps}, {"socp_total", r.iterations.socp_total},
                     {"solver_failures", r.iterations.solver_failures}};
  json steps = json::array();
  for (const auto& s : r.iterations.steps)
    steps.push_back({{"phase", s.phase}, {"alpha", s.alpha}, {"outcome", to_string(s.outcome)}, {"rho", s.rho},
                     {"eta", s.eta}, {"ccp_iterations", s.ccp_iterations}, {"converged", s.ccp_converged}});
  x["alpha_steps"] = steps;
  const SecondStartSummary& ss = r.second_start;
  json seed = scan_json(ss.plane);
  seed["run"] = ss.ran();
  seed["used"] = ss.bisection_used();
  seed["point_used"] = ss.point_used();
  seed["alpha_from_start"] = ss.alpha_from_start;
  seed["narrow"] = scan_json(ss.narrow);
  seed["narrow"]["seed"] = ss.from_narrow();
  x["global_seed"] = seed;
  json active = json::array();
  for (const auto& a : r.constraints.active) active.push_back({{"constraint", a.family}, {"f_hz", a.f_hz}, {"value", a.value}});
  x["active_constraints"] = active;
  const ConstraintCheck& check = r.constraints.check;
  x["constraint_check"] = {{"holds", check.holds()},
                           {"ws_19_worst", check.ws_19.worst}, {"ws_19_worst_f_hz", check.ws_19.worst_f_hz},
                           {"circle_20_worst", check.circle_20.worst}, {"circle_20_worst_f_hz", check.circle_20.worst_f_hz},
                           {"gershgorin_21_worst", check.gershgorin_21.worst},
                           {"gershgorin_21_worst_f_hz", check.gershgorin_21.worst_f_hz},
                           {"params_22", check.params_22},
                           {"ws_19_violated_f_hz", check.ws_19.violated_f_hz},
                           {"circle_20_violated_f_hz", check.circle_20.violated_f_hz},
                           {"gershgorin_21_violated_f_hz", check.gershgorin_21.violated_f_hz},
                           {"ws_19_violated_ranges_hz", check.ws_19.violated_ranges_hz},
                           {"circle_20_violated_ranges_hz", check.circle_20.violated_ranges_hz},
                           {"gershgorin_21_violated_ranges_hz", check.gershgorin_21.violated_ranges_hz}};
  x["margins"] = margins(r.constraints.margins);
  x["margins_without_filter"] = margins(r.constraints.margins_plain);
  x["warnings"] = r.warnings;
  x["timings_s"] = {{"total", r.timings.total_s}, {"spectra", r.timings.spectra_s}, {"grid", r.timings.grid_s},
                    {"optimization", r.timings.optimization_s}, {"solver", r.timings.solver_s},
                    {"prediction", r.timings.prediction_s}};
  if (r.cascade) {  // the whole cascade; the single-filter keys above hold its first section
    x["cascade"] = {{axis_name(r.axis), cascade_sections_json(r.cascade->sections)}};
    x["cascade_design"] = {{axis_name(r.axis), cascade_design_json(*r.cascade)}};
  }
  x["designer_version"] = version();
  return io::to_json(f);
}

}  // namespace scantwin::designer

namespace scantwin::designer {

nlohmann::json multi_result_to_json(const MultiAxisResult& m, bool feasible, const std::string& reason) {
  if (m.axes.empty()) throw std::invalid_argument("multi_result_to_json: no axis");
  nlohmann::json j = result_to_json(m.axes.front());
  j["feasible"] = feasible;
  if (!feasible) j["reason"] = reason;
  nlohmann::json cascade = nlohmann::json::object(), axes = nlohmann::json::object(),
                 design = nlohmann::json::object();
  for (const DesignResult& r : m.axes) {
    const std::string name = axis_name(r.axis);
    if (r.feasible()) cascade[name] = cascade_sections_json(m.filters[static_cast<std::size_t>(r.axis)]);
    nlohmann::json a = {{"feasible", r.feasible()}, {"alpha", r.alpha.value}, {"alpha_single",
                         r.cascade ? r.cascade->alpha_single : r.alpha.value}};
    if (!r.reason.empty()) a["reason"] = r.reason;
    if (r.cascade) design[name] = cascade_design_json(*r.cascade);
    axes[name] = a;
  }
  j["cascade"] = cascade;
  if (design.empty()) j.erase("cascade_design");
  else j["cascade_design"] = design;
  j["axes"] = axes;
  const MimoCheck& mc = m.mimo;
  j["mimo"] = {{"stable", mc.stable()},
               {"resolved", mc.resolved},
               {"encirclement_change", mc.encirclement_change},
               {"winding_turns", mc.winding_turns},
               {"max_phase_step_deg", mc.max_phase_step_deg},
               {"end_deviation", mc.end_deviation},
               {"min_singular_value", mc.min_sv},
               {"min_singular_value_f_hz", mc.min_sv_f_hz},
               {"min_singular_value_without_filters", mc.min_sv_plain},
               {"min_singular_value_without_filters_f_hz", mc.min_sv_plain_f_hz},
               {"summary", mc.summary()}};
  if (m.rms_without && m.rms_with) {
    nlohmann::json rms = nlohmann::json::object();
    for (int a = 0; a < kNumAxes; ++a) rms[axis_name(a)] = {{"without", (*m.rms_without)(a)}, {"with", (*m.rms_with)(a)}};
    j["predicted_rms"] = rms;  // eq. 29 with every axis' filters at once
  }
  return j;
}

}  // namespace scantwin::designer
