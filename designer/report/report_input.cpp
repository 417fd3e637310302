// Builds a ReportInput from the designer's inputs and results (see report.h). All math goes through the
// designer's public free functions; this file only gathers and reshapes data.
#include <chrono>
#include <map>
#include <cmath>
#include <stdexcept>

#include "designer/core/constraints.h"
#include "designer/core/disturbance.h"
#include "designer/core/prediction.h"
#include "designer/core/spectra.h"
#include "designer/core/version.h"
#include "designer/io/filter_cascade.h"
#include "designer/report/report.h"
#include "designer/report/svg_plot.h"
#include "twin/peak_filter.h"

namespace scantwin::report {

namespace {

MarginsData to_margins(const designer::Margins& m) {
  return {m.gain_margin_db, m.phase_margin_deg, m.min_circle_distance, m.min_circle_distance_f_hz, m.modulus_margin};
}

std::array<double, 6> to_array(const Vec6& v) {
  std::array<double, 6> a{};
  for (int i = 0; i < kNumAxes; ++i) a[i] = v(i);
  return a;
}

void add_source(ReportInput& r, const std::string& role, const std::string& file) {
  if (!file.empty()) r.provenance.emplace_back(role, file);
}

struct FilterValues {
  bool has_filter = false;
  PeakFilter filter;
  // Per axis index: the cascade (sections, alpha, stages) where the result has one; the designed
  // axis without an entry has the single filter above.
  std::map<int, AxisCascade> cascades;
};

// The axis' loop data on its own design grid (L0, |d|, lambda, Gershgorin band, L with `sections`).
void fill_axis_loop(AxisCascade& ac, const designer::DesignGrid& g) {
  ac.frequency.freq_hz = g.freq_hz;
  ac.frequency.loop_without = g.L0;
  ac.frequency.disturbance = g.d;
  ac.frequency.lambda = g.lambda;
  ac.frequency.loop_with = designer::cascade_loop(g, ac.sections);
  ac.alpha_plain = designer::alpha_limit(g, 1.0, 1.0);  // rho = eta: F = 1
  ac.f_c_hz = g.f_c_hz;
  ac.band_lo_hz = g.band_lo_hz;
  ac.band_hi_hz = g.band_hi_hz;
}

// Everything common to both entry points: frequency data on the design grid, regions, spectra, RMS.
void fill_common(ReportInput& r, const designer::DesignInput& in, const designer::Options& options,
                 const FilterValues& fv, const ReportSources& sources, const ScanRecord* measured,
                 designer::DesignGrid* grid_out) {
  if (in.axis < 0 || in.axis >= kNumAxes) throw std::invalid_argument("report: axis index out of range");
  if (in.errors.regions.empty()) throw std::invalid_argument("report: the error record has no regions");
  if (!(std::isfinite(fv.filter.omega_rad_s) && fv.filter.omega_rad_s > 0.0))
    throw std::invalid_argument("report: the filter frequency omega must be finite and > 0 rad/s");
  r.axis = in.axis;
  r.has_filter = fv.has_filter;
  r.filter = fv.filter;
  r.margins_required = options.margins;
  r.beta = options.beta;

  const DisturbanceSpectrum dist =
      in.disturbance ? *in.disturbance : designer::estimate_disturbance(in.plant, in.controller, in.errors);
  *grid_out = designer::make_design_grid(in.plant, in.controller, dist, in.axis, fv.filter.omega_rad_s, options);
  const designer::DesignGrid& g = *grid_out;
  r.sigma = g.sigma;
  r.r_m = g.r_m;
  r.f_c_hz = g.f_c_hz;
  r.band_lo_hz = g.band_lo_hz;
  r.band_hi_hz = g.band_hi_hz;
  r.frequency.freq_hz = g.freq_hz;
  r.frequency.loop_without = g.L0;
  r.frequency.disturbance = g.d;
  r.frequency.lambda = g.lambda;
  designer::Eq29Predictor::CascadeBank bank;  // every axis' cascade (issue 20), for eq. 29
  if (fv.has_filter) {
    // The designed axis' whole cascade (a single filter: one peak), then every other filtered axis.
    const auto own = fv.cascades.find(in.axis);
    AxisCascade ac = own != fv.cascades.end() ? own->second : AxisCascade{};
    ac.axis = in.axis;
    if (ac.sections.empty()) ac.sections = {designer::FilterSection::peak(fv.filter, fv.filter.omega_rad_s)};
    fill_axis_loop(ac, g);
    r.frequency.loop_with = ac.frequency.loop_with;
    bank[static_cast<std::size_t>(in.axis)] = ac.sections;
    r.cascades.push_back(std::move(ac));
    for (const auto& [a, other] : fv.cascades) {
      if (a == in.axis || other.sections.empty()) continue;
      AxisCascade oc = other;
      oc.axis = a;
      double omega = fv.filter.omega_rad_s;  // the grid's omega is only the single filter's; any peak's will do
      for (const auto& sec : oc.sections)
        if (sec.kind == designer::FilterSection::Kind::Peak) {
          omega = sec.omega_rad_s;
          break;
        }
      fill_axis_loop(oc, designer::make_design_grid(in.plant, in.controller, dist, a, omega, options));
      bank[static_cast<std::size_t>(a)] = oc.sections;
      r.cascades.push_back(std::move(oc));
    }
  }

  // "after": measured record, or eq. 29 prediction with the filter, or nothing (no filter).
  std::optional<ScanRecord> after;
  if (measured) {
    if (measured->regions.size() != in.errors.regions.size())
      throw std::invalid_argument("report: the measured record has " + std::to_string(measured->regions.size()) +
                                  " regions, the errors " + std::to_string(in.errors.regions.size()));
    for (std::size_t i = 0; i < measured->regions.size(); ++i)
      if (measured->regions[i].region != in.errors.regions[i].region)
        throw std::invalid_argument("report: measured region " + std::to_string(measured->regions[i].region) +
                                    " does not match error region " + std::to_string(in.errors.regions[i].region));
    after = *measured;
    r.after_kind = AfterKind::Measured;
  } else if (fv.has_filter) {
    designer::Eq29Predictor predictor(in.plant, in.controller);
    // eq. 29 with every axis' whole cascade at once (a single filter: exactly the paper's).
    after = r.cascades.size() == 1 && r.cascades.front().sections.size() == 1
                ? predictor.predict(in.errors, in.axis, fv.filter)
                : predictor.predict_cascades(in.errors, bank);
    r.after_kind = AfterKind::Predicted;
  }

  designer::FftSpectrumAnalyzer analyzer;
  const double f_max = g.freq_hz.back();
  auto axis_spectrum = [&](const RegionRecord& reg, std::vector<double>* f, std::vector<double>& a) {
    const designer::BinSpectrum s = analyzer.region_spectrum(reg);
    for (std::size_t b = 0; b < s.freq_hz.size(); ++b) {
      if (s.freq_hz[b] > f_max) break;
      if (f) f->push_back(s.freq_hz[b]);
      a.push_back(s.amplitude[b](in.axis));
    }
  };
  for (std::size_t i = 0; i < in.errors.regions.size(); ++i) {
    const RegionRecord& reg = in.errors.regions[i];
    RegionData rd;
    rd.region = reg.region;
    rd.t_before_s = reg.t_s;
    rd.before.resize(reg.samples());
    for (std::size_t n = 0; n < reg.samples(); ++n) rd.before[n] = reg.error(in.axis, static_cast<Eigen::Index>(n));
    axis_spectrum(reg, &rd.spectrum_freq_hz, rd.spectrum_before);
    if (after) {
      const RegionRecord& ar = after->regions[i];
      rd.t_after_s = ar.t_s;
      rd.after.resize(ar.samples());
      for (std::size_t n = 0; n < ar.samples(); ++n) rd.after[n] = ar.error(in.axis, static_cast<Eigen::Index>(n));
      if (ar.samples() == reg.samples() && std::abs(ar.sample_period_s - reg.sample_period_s) <=
                                               io::kSamplePeriodRelativeTolerance * reg.sample_period_s) {
        axis_spectrum(ar, nullptr, rd.spectrum_after);
      } else {  // a measured region of another length: its own bins are not those of "before"
        throw std::invalid_argument("report: measured region " + std::to_string(ar.region) +
                                    " has a different length or sample period than the error record's");
      }
    }
    r.regions.push_back(std::move(rd));
  }
  r.rms_before = to_array(designer::pooled_rms(in.errors));
  if (after) r.rms_after = to_array(designer::pooled_rms(*after));

  add_source(r, "plant FRF P", sources.plant);
  add_source(r, "controller FRF C", sources.controller);
  add_source(r, "scan errors (without filter)", sources.errors);
  add_source(r, "disturbance |d|", sources.disturbance.empty() && !in.disturbance ? std::string("estimated from the errors (eq. 10)")
                                                                                 : sources.disturbance);
  add_source(r, "design settings", sources.config);
  add_source(r, "filter", sources.filter);
  add_source(r, "scan errors (with filter, measured)", sources.measured);
  r.provenance.emplace_back("designed axis", axis_name(in.axis));
  r.provenance.emplace_back("FRF grid", std::to_string(g.size()) + " points, " + svg::format_number(g.freq_hz.front()) +
                                            " - " + svg::format_number(g.freq_hz.back()) + " Hz");
  std::size_t samples = 0;
  for (const auto& reg : in.errors.regions) samples += reg.samples();
  r.provenance.emplace_back("scan record", std::to_string(in.errors.regions.size()) + " regions, " +
                                               std::to_string(samples) + " samples, T = " +
                                               svg::format_number(in.errors.regions.front().sample_period_s * 1e3) + " ms");
  r.provenance.emplace_back("designer version", designer::version());
}

}  // namespace


namespace {

// One design result's cascade as the report shows it (empty: no cascade, the single filter).
std::optional<AxisCascade> result_cascade(const designer::DesignResult& result) {
  if (!result.feasible() || !result.cascade) return std::nullopt;
  AxisCascade ac;
  ac.axis = result.axis;
  ac.sections = result.cascade->sections;
  ac.alpha = result.alpha.value;
  ac.alpha_single = result.cascade->alpha_single;
  ac.stages = result.cascade->stages;
  return ac;
}

ReportInput from_result(const designer::DesignInput& input, const designer::Options& options,
                        const designer::DesignResult& result, const ReportSources& sources,
                        const ScanRecord* measured_after, FilterValues fv) {
  options.validate();
  const auto t0 = std::chrono::steady_clock::now();
  ReportInput r;
  designer::DesignGrid grid;
  fill_common(r, input, options, fv, sources, measured_after, &grid);
  r.feasible = result.feasible();
  r.status = designer::to_string(result.status);
  r.reason = result.reason;
  r.warnings = result.warnings;
  r.alpha = result.alpha.value;
  r.alpha_plain = result.alpha.plain;
  r.alpha_ng = result.alpha.ng;
  r.alpha_steps = result.iterations.alpha_steps;
  r.socp_total = result.iterations.socp_total;
  for (const auto& a : result.constraints.active) r.active.push_back({a.family, a.f_hz, a.value});
  r.margins_without = to_margins(result.constraints.margins_plain);
  r.margins_with = to_margins(result.constraints.margins);
  r.constraints_hold = result.feasible() && result.constraints.check.holds();
  const auto& t = result.timings;
  r.timings_s = {{"design total", t.total_s},         {"spectra (eq. 10)", t.spectra_s},
                 {"design grid", t.grid_s},           {"optimization (bisection + CCP)", t.optimization_s},
                 {"of which SOCP solver", t.solver_s}, {"eq. 29 prediction (RMS)", t.prediction_s}};
  r.timings_s.emplace_back("report data",
                           std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  if (!r.cascades.empty() && !(r.cascades.front().alpha > 0.0)) r.cascades.front().alpha = r.alpha;
  return r;
}

}  // namespace

ReportInput make_report_input(const designer::DesignInput& input, const designer::Options& options,
                              const designer::DesignResult& result, const ReportSources& sources,
                              const ScanRecord* measured_after) {
  FilterValues fv{result.feasible(), result.filter, {}};
  if (auto ac = result_cascade(result)) fv.cascades[result.axis] = std::move(*ac);
  return from_result(input, options, result, sources, measured_after, std::move(fv));
}

ReportInput make_report_input(const designer::DesignInput& input, const designer::Options& options,
                              const designer::MultiAxisResult& multi, const ReportSources& sources) {
  if (multi.axes.empty()) throw std::invalid_argument("report: the multi-axis result has no axis");
  const designer::DesignResult& first = multi.axes.front();
  if (first.axis != input.axis)
    throw std::invalid_argument("report: the design input is for axis '" + axis_name(input.axis) +
                                "', the result's first axis is '" + axis_name(first.axis) + "'");
  FilterValues fv{first.feasible(), first.filter, {}};
  for (const designer::DesignResult& r : multi.axes) {
    if (!r.feasible()) continue;
    AxisCascade ac = result_cascade(r).value_or(AxisCascade{});
    ac.axis = r.axis;
    ac.sections = multi.filters[static_cast<std::size_t>(r.axis)];  // what the MIMO check and eq. 29 used
    ac.alpha = r.alpha.value;
    if (!ac.sections.empty()) fv.cascades[r.axis] = std::move(ac);
  }
  return from_result(input, options, first, sources, nullptr, std::move(fv));
}

ReportInput make_report_input(const designer::DesignInput& input, const designer::Options& options,
                              const io::FilterResultFile& filter, const ReportSources& sources,
                              const ScanRecord* measured_after) {
  options.validate();
  const auto t0 = std::chrono::steady_clock::now();
  if (auto a = axis_index(filter.axis); !a || *a != input.axis)
    throw std::invalid_argument("report: the filter file is for axis '" + filter.axis + "', the report for axis '" +
                                axis_name(input.axis) + "'");
  const PeakFilter& pf = filter.filter;
  const bool usable = filter.feasible && std::isfinite(pf.rho) && std::isfinite(pf.eta) &&
                      pf.eta >= 0.0 && pf.rho > pf.eta;
  ReportInput r;
  FilterValues fv{usable, pf, {}};
  if (usable) {
    std::map<int, designer::FilterFileCascade> file_cascades;
    try {
      file_cascades = designer::read_filter_cascades(filter, sources.filter.empty() ? "filter.json" : sources.filter);
    } catch (const io::DataError& e) {
      throw std::invalid_argument(e.what());
    }
    for (auto& [a, fc] : file_cascades) {
      AxisCascade ac;
      ac.axis = a;
      ac.sections = std::move(fc.sections);
      ac.alpha = fc.alpha;
      ac.alpha_single = fc.alpha_single;
      ac.stages = std::move(fc.stages);
      fv.cascades[a] = std::move(ac);
    }
  }
  designer::DesignGrid grid;
  fill_common(r, input, options, fv, sources, measured_after, &grid);
  r.feasible = filter.feasible;
  r.alpha = filter.alpha;
  if (!r.cascades.empty() && !(r.cascades.front().alpha > 0.0)) r.cascades.front().alpha = r.alpha;
  const nlohmann::json& x = filter.extra;
  auto num = [&](const char* key, double fallback) {
    return x.contains(key) && x[key].is_number() ? x[key].get<double>() : fallback;
  };
  r.status = x.contains("status") && x["status"].is_string() ? x["status"].get<std::string>()
                                                              : (filter.feasible ? "Feasible" : "Infeasible");
  if (x.contains("reason") && x["reason"].is_string()) r.reason = x["reason"].get<std::string>();
  if (x.contains("warnings") && x["warnings"].is_array())
    for (const auto& w : x["warnings"])
      if (w.is_string()) r.warnings.push_back(w.get<std::string>());
  r.alpha_ng = num("alpha_ng", 0.0);
  if (x.contains("iterations") && x["iterations"].is_object()) {
    const auto& it = x["iterations"];
    if (it.contains("alpha_steps") && it["alpha_steps"].is_number_integer()) r.alpha_steps = it["alpha_steps"].get<int>();
    if (it.contains("socp_total") && it["socp_total"].is_number_integer()) r.socp_total = it["socp_total"].get<int>();
  }
  // Recomputed from the data (independent of what the file claims).
  r.alpha_plain = designer::alpha_limit(grid, 1.0, 1.0);  // rho = eta: F = 1
  r.margins_without = to_margins(designer::loop_margins(grid, 1.0, 1.0));
  if (usable) {
    // With the designed axis' whole cascade (a single filter: one peak, exactly eqs. 19-22 of the paper).
    const designer::Cascade& own = r.cascades.front().sections;
    r.margins_with = to_margins(designer::loop_margins_of(grid, designer::cascade_loop(grid, own)));
    const designer::ConstraintCheck c = designer::check_cascade(grid, own, filter.alpha, 1e-9, options.active_tol);
    r.constraints_hold = c.holds();
    for (const designer::FamilyCheck* f : {&c.ws_19, &c.circle_20, &c.gershgorin_21})
      for (const auto& [f_hz, v] : f->active) r.active.push_back({f->name, f_hz, v});
    if (std::abs(grid.beta * pf.eta - pf.rho) <= options.active_tol * pf.rho)
      r.active.push_back({"params_22_rho_eq_beta_eta", 0.0, grid.beta * pf.eta - pf.rho});
    if (pf.rho >= 1.0 - options.active_tol) r.active.push_back({"params_22_rho_eq_1", 0.0, pf.rho - 1.0});
    if (!c.holds()) r.warnings.push_back("direct check of eqs. 19-22 at this filter: " + c.violation_summary());
  } else {
    r.margins_with = r.margins_without;
  }
  if (x.contains("timings_s") && x["timings_s"].is_object())
    for (const auto& [k, v] : x["timings_s"].items())
      if (v.is_number()) r.timings_s.emplace_back("design " + k, v.get<double>());
  r.timings_s.emplace_back("report data",
                           std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  return r;
}

}  // namespace scantwin::report
