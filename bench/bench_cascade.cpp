// Benchmark of the cascade design (issue 20) against the paper's single filter, side by side in one run.
//
//   bench_cascade [CASE_DIR ...] [--filters K] [--axis x[,y...]] [--repeat N]
//
// Per case (a directory with plant.csv, controller.csv, errors.csv [, design.yaml]; default
// tests/data/public_paperlike) and axis, four designs from the same data:
//   (a) the paper's single filter (the default options: one filter, omega fixed, no compensator)
//   (b) the single filter with omega tuned within +-5 % of its line
//   (c) K peak filters designed jointly (omega tuned)
//   (d) K peak filters + a lead/lag compensator
// and prints alpha, the eq. 29 prediction of the axis' RMS (count), the ratio to (a), the sections, and
// the design time (whole design_peak_filter without the eq. 29 prediction; min over N repeats).
// The multi-axis timing (all axes given, (d) on each): min over N repeats of the sum over the axes.
// Where the case directory holds the twin's scenario (scenario.resolved.yaml, as `stage_sim export`
// writes it), each design is also put to the twin's own check of a received filter set
// (stage_sim/node/node_filter_check.h: its realization of the sections, its FRF counts refined near
// sharp filters, its model's closed loop, the circle and Gershgorin conditions): an independent verdict.
#include <algorithm>
#include <chrono>
#include <ctime>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "designer/core/design.h"
#include "designer/io/design_yaml.h"
#include "stage_sim/node/node_filter_check.h"
#include "stage_sim/scenario/scenario_yaml.h"
#include "twin/io/data_files.h"

using namespace scantwin;
using namespace scantwin::designer;
using Clock = std::chrono::steady_clock;

namespace {
double secs(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

std::string sections_text(const DesignResult& r) {
  std::ostringstream s;
  s.precision(4);
  if (!r.cascade) {
    s << "peak " << r.filter.omega_rad_s / (2 * M_PI) << " Hz rho " << r.filter.rho << " eta " << r.filter.eta;
    return s.str();
  }
  for (const FilterSection& f : r.cascade->sections) {
    if (f.kind == FilterSection::Kind::Peak)
      s << "[peak " << f.omega_rad_s / (2 * M_PI) << " Hz rho " << f.rho << " eta " << f.eta << "] ";
    else
      s << "[lead w_z " << f.w_z_rad_s / (2 * M_PI) << " Hz w_p " << f.w_p_rad_s / (2 * M_PI) << " Hz] ";
  }
  return s.str();
}

// Every section's coefficients to 17 digits (enough to tell two doubles apart).
std::string exact_sections_text(const DesignResult& r) {
  std::ostringstream s;
  s.precision(17);
  for (const FilterSection& f : result_sections(r))
    if (f.kind == FilterSection::Kind::Peak)
      s << "[peak omega " << f.omega_rad_s << " rho " << f.rho << " eta " << f.eta << "] ";
    else
      s << "[lead w_z " << f.w_z_rad_s << " w_p " << f.w_p_rad_s << "] ";
  return s.str();
}

bool same_sections(const Cascade& a, const Cascade& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (a[i].kind != b[i].kind || a[i].omega_rad_s != b[i].omega_rad_s || a[i].rho != b[i].rho || a[i].eta != b[i].eta ||
        a[i].line_omega_rad_s != b[i].line_omega_rad_s || a[i].w_z_rad_s != b[i].w_z_rad_s || a[i].w_p_rad_s != b[i].w_p_rad_s)
      return false;
  return true;
}

// Two design_axes results bit for bit equal: every axis' status, alpha, filter, sections, warnings,
// cascade counters and notes, and the MIMO check's figures (not the timings).
bool same_result(const MultiAxisResult& a, const MultiAxisResult& b) {
  if (a.axes.size() != b.axes.size()) return false;
  for (std::size_t i = 0; i < a.axes.size(); ++i) {
    const DesignResult &x = a.axes[i], &y = b.axes[i];
    if (x.axis != y.axis || x.status != y.status || x.alpha.value != y.alpha.value ||
        !same_sections(result_sections(x), result_sections(y)) || x.warnings != y.warnings ||
        x.filter.rho != y.filter.rho || x.filter.eta != y.filter.eta || x.filter.omega_rad_s != y.filter.omega_rad_s)
      return false;
    if (x.cascade && (x.cascade->socps != y.cascade->socps || x.cascade->accepted != y.cascade->accepted ||
                      x.cascade->notes != y.cascade->notes))
      return false;
  }
  return a.mimo.summary() == b.mimo.summary();
}

// --variants: the growth's search settings side by side in one run, interleaved per repeat: "old"
// (options.h CascadeOptions::joint_min_gain 0, as before 2026-12-22) and "new" (the defaults). Per variant:
// every axis' alpha and sections, eq. 29 x RMS with x's cascade alone, SOCPs, CPU and wall (min).
void compare_growth_variants(const DesignInput& in, const std::vector<int>& axes, const Options& base, int repeat) {
  struct Variant {
    const char* name;
    Options o;
  };
  std::vector<Variant> v(2, {"", base});
  v[0].name = "old (joint_min_gain 0)";
  v[0].o.cascade.joint_min_gain = 0.0;
  v[1].name = "new (defaults)";
  std::vector<double> cpu(v.size(), INFINITY), wall(v.size(), INFINITY);
  std::vector<MultiAxisResult> res(v.size());
  DesignHooks no_pred;
  no_pred.predict_rms = false;
  for (int rep = 0; rep < repeat; ++rep)
    for (std::size_t i = 0; i < v.size(); ++i) {
      const auto t0 = Clock::now();
      const std::clock_t c0 = std::clock();
      res[i] = design_axes(in, axes, v[i].o, no_pred);
      wall[i] = std::min(wall[i], secs(t0));
      cpu[i] = std::min(cpu[i], static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC);
    }
  std::printf("  growth variants (design_axes, min over %d repeats; eq. 29 x RMS with x's cascade alone):\n", repeat);
  for (std::size_t i = 0; i < v.size(); ++i) {
    const MultiAxisResult full = design_axes(in, axes, v[i].o);  // with the eq. 29 prediction
    std::printf("  | %s | cpu %.1f ms | wall %.1f ms |", v[i].name, cpu[i] * 1e3, wall[i] * 1e3);
    for (const DesignResult& r : full.axes) {
      const double rms = r.rms_with ? (*r.rms_with)(0) : NAN;
      std::printf(" %s: alpha %.6g, %zu sections, %d SOCPs%s%s |", axis_name(r.axis).c_str(), r.alpha.value,
                  result_sections(r).size(), r.cascade ? r.cascade->socps : 0,
                  r.axis == 0 ? (", eq29 x " + std::to_string(rms)).c_str() : "", "");
    }
    std::printf(" MIMO %s\n", full.mimo.stable() ? "stable" : "NOT STABLE");
    for (const DesignResult& r : full.axes) std::printf("      %s: %s\n", axis_name(r.axis).c_str(), sections_text(r).c_str());
  }
}

// The design as the designer node puts it on the wire (one axis): peaks in series, then the lead/lag.
net::FilterSetMsg filter_set_of(const DesignResult& r) {
  net::FilterSetMsg set;
  set.design_id = 1;
  net::AxisFiltersMsg& ax = set.axes[static_cast<std::size_t>(r.axis)];
  if (!r.cascade) {
    ax.filters.push_back(r.filter);
    return set;
  }
  for (const FilterSection& f : r.cascade->sections)
    if (f.kind == FilterSection::Kind::Peak) ax.filters.push_back(f.as_peak());
    else ax.compensator = LeadLag{LeadLag::kind_of(f.w_z_rad_s, f.w_p_rad_s), f.w_z_rad_s, f.w_p_rad_s};
  return set;
}
}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> dirs;
  std::vector<int> axes = {0};
  int filters = 2, repeat = 3;
  bool only_axes = false, variants = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--filters" && i + 1 < argc) filters = std::atoi(argv[++i]);
    else if (a == "--repeat" && i + 1 < argc) repeat = std::max(1, std::atoi(argv[++i]));
    else if (a == "--only-axes") only_axes = true;
    else if (a == "--variants") variants = true;
    else if (a == "--axis" && i + 1 < argc) {
      axes.clear();
      std::stringstream ss(argv[++i]);
      std::string name;
      while (std::getline(ss, name, ','))
        if (const auto ax = axis_index(name)) axes.push_back(*ax);
        else {
          std::fprintf(stderr, "bench_cascade: --axis: unknown axis '%s'\n", name.c_str());
          return 2;
        }
    } else if (!a.empty() && a[0] != '-') dirs.push_back(a);
    else {
      std::fprintf(stderr, "usage: bench_cascade [CASE_DIR ...] [--filters K] [--axis x[,y...]] [--repeat N] [--only-axes] [--variants]\n");
      return a == "--help" ? 0 : 2;
    }
  }
  if (dirs.empty()) dirs.push_back("tests/data/public_paperlike");
  try {
    for (const std::string& dir : dirs) {
      DesignInput in;
      in.plant = io::read_plant_csv(dir + "/plant.csv");
      in.controller = io::read_controller_csv(dir + "/controller.csv", {&in.plant.freq_hz, "plant.csv"});
      in.errors = io::read_errors_csv(dir + "/errors.csv");
      Options base;
      if (std::filesystem::exists(dir + "/design.yaml")) base = load_design_yaml(dir + "/design.yaml");
      std::optional<twin::Scenario> model;
      if (std::filesystem::exists(dir + "/scenario.resolved.yaml"))
        model = stage_sim::load_scenario_file(dir + "/scenario.resolved.yaml");
      std::printf("case %s: %zu FRF points, %zu regions, K = %d\n", dir.c_str(), in.plant.size(),
                  in.errors.regions.size(), filters);
      for (int axis : axes) {
        if (only_axes) break;
        in.axis = axis;
        struct Variant {
          const char* name;
          Options o;
        };
        std::vector<Variant> v(4, {"", base});
        v[0].name = "(a) single (paper)";
        v[1].name = "(b) single, omega tuned";
        v[1].o.cascade.tune_omega = true;
        v[2].name = "(c) K filters jointly";
        v[2].o.cascade.tune_omega = true;
        v[2].o.cascade.filters = filters;
        v[3].name = "(d) K filters + lead/lag";
        v[3].o.cascade = v[2].o.cascade;
        v[3].o.cascade.compensator = true;
        double rms_a = 0.0;
        std::printf("  axis %s\n", axis_name(axis).c_str());
        std::printf("  %-26s %12s %12s %9s %10s %9s  %s\n", "design", "alpha", "eq29 RMS", "vs (a)", "wall ms", "cpu ms",
                    "sections");
        for (std::size_t i = 0; i < v.size(); ++i) {
          DesignResult r;
          double t_min = INFINITY, cpu_min = INFINITY;
          DesignHooks no_pred;
          no_pred.predict_rms = false;
          for (int rep = 0; rep < repeat; ++rep) {
            const auto t0 = Clock::now();
            const std::clock_t c0 = std::clock();
            r = design_peak_filter(in, v[i].o, no_pred);
            const double t = secs(t0);
            t_min = std::min(t_min, t);
            cpu_min = std::min(cpu_min, static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC);
          }
          r = design_peak_filter(in, v[i].o);  // with the eq. 29 prediction
          const double rms = r.rms_with ? (*r.rms_with)(axis) : NAN;
          if (i == 0) rms_a = rms;
          std::printf("  %-26s %12.6g %12.5g %8.1f%% %10.2f %9.2f  %s%s\n", v[i].name, r.alpha.value, rms,
                      100.0 * (rms / rms_a - 1.0), t_min * 1e3, cpu_min * 1e3, r.feasible() ? "" : "INFEASIBLE ",
                      sections_text(r).c_str());
          if (model && r.feasible()) {
            stage_sim::FilterSafetyOptions so;
            so.margins = v[i].o.margins;
            so.gershgorin_band = v[i].o.gershgorin_band;
            const stage_sim::FilterCheckResult chk = stage_sim::check_filter_set(
                filter_set_of(r), in.plant, in.controller, model->control_period_s(), so, *model);
            std::printf("  %-26s   twin's check: %s; %s\n", "", chk.accepted ? "accepted" : ("REJECTED: " + chk.reason).c_str(),
                        chk.figures().c_str());
          }
          if (r.cascade)
            for (const CascadeStage& st : r.cascade->stages)
              std::printf("  %-26s   stage %-28s alpha %.6g (%d sections)\n", "", st.what.c_str(), st.alpha, st.sections);
          if (r.cascade)
            for (const std::string& n : r.cascade->notes) std::printf("  %-26s   note: %s\n", "", n.c_str());
          if (r.cascade)
            std::printf("  %-26s   %d sweeps, %d SOCPs, %d accepted, %d seed points (%d used), joint steps %d (%d taken, "
                        "%d stationary), cascade %.2f ms\n", "",
                        r.cascade->sweeps, r.cascade->socps, r.cascade->accepted, r.cascade->seed_points,
                        r.cascade->seeds_used, r.cascade->joint_steps, r.cascade->joint_taken, r.cascade->joint_stationary,
                        r.cascade->time_s * 1e3);
        }
      }
      if (axes.size() > 1) {
        // design_axes: every axis (d), then the MIMO check (generalized Nyquist, min singular value);
        // with the axes in parallel threads (the default) and serially, interleaved, and the two
        // results compared bit for bit.
        Options o = base;
        o.cascade.tune_omega = o.cascade.compensator = true;
        o.cascade.filters = filters;
        Options serial = o;
        serial.parallel_axes = false;
        DesignHooks no_pred;
        no_pred.predict_rms = false;
        std::vector<double> wall[2], cpu[2], crit;
        MultiAxisResult m[2];
        for (int rep = 0; rep < repeat; ++rep)
          for (int par = 1; par >= 0; --par) {
            const auto t0 = Clock::now();
            const std::clock_t c0 = std::clock();
            m[par] = design_axes(in, axes, par ? o : serial, no_pred);
            wall[par].push_back(secs(t0));
            cpu[par].push_back(static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC);
            if (par) continue;
            // On an idle machine with a core per axis the parallel wall time is the serial part (spectra,
            // MIMO check) plus the slowest axis: the serial CPU less every axis' own thread CPU plus the
            // largest of them (DesignResult timings.axis_cpu_s).
            double sum = 0.0, most = 0.0;
            for (const DesignResult& x : m[par].axes) {
              sum += x.timings.axis_cpu_s;
              most = std::max(most, x.timings.axis_cpu_s);
            }
            crit.push_back(cpu[par].back() - sum + most);
          }
        std::sort(crit.begin(), crit.end());
        std::printf("  critical path (serial CPU - axes' own CPU + slowest axis' CPU, the parallel wall on idle cores): "
                    "min %.2f ms, median %.2f ms\n", crit.front() * 1e3, crit[crit.size() / 2] * 1e3);
        for (int par = 1; par >= 0; --par) {
          std::sort(wall[par].begin(), wall[par].end());
          std::sort(cpu[par].begin(), cpu[par].end());
          std::printf("  design_axes, %zu axes x (d) with K = %d + MIMO check, %s: wall min %.2f ms, median %.2f ms; cpu min "
                      "%.2f ms, median %.2f ms (%d repeats)\n",
                      axes.size(), filters, par ? "axes in parallel threads" : "serial", wall[par].front() * 1e3,
                      wall[par][wall[par].size() / 2] * 1e3, cpu[par].front() * 1e3, cpu[par][cpu[par].size() / 2] * 1e3,
                      repeat);
        }
        if (variants) compare_growth_variants(in, axes, o, repeat);
        std::printf("  parallel and serial results bit for bit equal: %s\n  %s\n", same_result(m[0], m[1]) ? "yes" : "NO",
                    m[1].mimo.summary().c_str());
        for (const DesignResult& r : m[1].axes) {
          std::printf("  axis %s: %s\n", axis_name(r.axis).c_str(), r.brief_report().c_str());
          std::printf("    alpha %.17g; %s\n", r.alpha.value, exact_sections_text(r).c_str());
          if (r.cascade)
            std::printf("    %d sweeps, %d SOCPs, joint steps %d (%d taken, %d stationary), cascade %.2f ms wall\n",
                        r.cascade->sweeps, r.cascade->socps, r.cascade->joint_steps, r.cascade->joint_taken,
                        r.cascade->joint_stationary, r.cascade->time_s * 1e3);
        }
      }
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_cascade: %s\n", e.what());
    return 2;
  }
  return 0;
}
