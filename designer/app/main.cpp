// `designer`: data-based peak-filter design from FRF data and a scan-error record (paper section 3).
//
//   designer design --plant plant.csv --controller controller.csv --errors errors.csv
//                   [--disturbance disturbance.csv] --axis x [--omega RAD_S] [--config design.yaml]
//                   [--export-cbf DIR] [--report brief|full|none] --out filter.json
//   designer solve-cbf FILE [--json] [--tol T] [--max-iterations N] [--verbose]
//   designer serve ...            (DDS process; designer/app/serve_command.h)
//   designer request ...          (ask a running `designer serve` to design again; designer/app/request_command.h)
//
// Exit status: 0 designed (or SOCP solved), 2 bad file or flag (one line on stderr naming the file, line
// and problem; no output file; every output path is checked, also against the inputs, before reading), 3 no feasible filter (filter.json written with feasible=false, reason on
// stderr in one line) or SOCP not solved, 1 internal error.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <regex>
#include <sstream>
#include <string>
#include <unistd.h>
#include <utility>
#include <vector>

#include "designer/core/design.h"
#include "designer/io/result_json.h"
#include "designer/io/design_yaml.h"
#include "designer/core/options.h"
#include "designer/io/cbf.h"
#include "designer/core/version.h"
#include "designer/app/serve_command.h"    // `designer serve` (a build without DDS says so and exits 2)
#include "designer/app/request_command.h"  // `designer request`
#include "twin/io/data_files.h"
#include "twin/io/output_paths.h"
#include "twin/io/mat/design_mat.h"
#include "designer/app/report_command.h"
#include "designer/report/report.h"  // `designer report` and `design --html`
#include "idl/app/cli.h"

namespace sd = scantwin::designer;
namespace io = scantwin::io;
namespace fs = std::filesystem;
using scantwin::cli::one_line;

namespace {

struct DesignArgs {
  std::string plant, controller, errors, disturbance, axis, config, export_cbf, out, html, report = "brief";
  std::string mat;  // --mat: the design's inputs and result as MAT v7.3 (twin/io/mat/design_mat.h)
  double omega = 0.0;
  // The cascade (issue 20), opt-in; override design.yaml's keys of the same names.
  std::string filters;  // "1".."4" or "auto"
  bool tune_omega = false, compensator = false;
};

// --filters K|auto as Options::cascade.filters (0 = auto); nullopt (and one line on stderr) if bad.
std::optional<int> parse_filters_flag(const std::string& v) {
  if (v == "auto") return 0;
  if (v.size() == 1 && v[0] >= '1' && v[0] <= '0' + sd::kMaxCascadeFilters) return v[0] - '0';
  std::cerr << "designer: --filters: expected 1.." << sd::kMaxCascadeFilters << " or auto (got '" << v << "')\n";
  return std::nullopt;
}

// --export-cbf writes step%03d_ccp%03d.cbf into its directory.
bool is_exported_cbf_name(const fs::path& p) {
  static const std::regex name(R"(step[0-9]{3,}_ccp[0-9]{3,}\.cbf)");
  return std::regex_match(p.filename().string(), name);
}

// Every output path checked against the inputs and each other before anything is read: an output that
// is an input would overwrite it (lost data). Prints one line and returns false on the first problem.
bool check_output_paths(const DesignArgs& a) {
  const std::vector<std::pair<std::string, std::string>> inputs = {
      {"--plant", a.plant}, {"--controller", a.controller}, {"--errors", a.errors},
      {"--disturbance", a.disturbance}, {"--config", a.config}};
  std::vector<std::pair<std::string, std::string>> outputs = {{"--out", a.out}};
  if (!a.html.empty()) outputs.emplace_back("--html", a.html);
  if (!a.mat.empty()) outputs.emplace_back("--mat", a.mat);
  auto fail = [](const std::string& path, const std::string& flag, const std::string& problem) {
    std::cerr << path << ":0: " << flag << ": " << problem << "\n";
    return false;
  };
  if (const std::string problem = io::check_output_paths(inputs, outputs); !problem.empty()) {
    std::cerr << problem << "\n";
    return false;
  }
  if (!a.export_cbf.empty()) {
    std::error_code ec;
    if (fs::exists(a.export_cbf, ec) && !fs::is_directory(a.export_cbf, ec))
      return fail(a.export_cbf, "--export-cbf", "exists and is not a directory");
    const fs::path dir = fs::weakly_canonical(a.export_cbf, ec);
    auto all = inputs;
    all.insert(all.end(), outputs.begin(), outputs.end());
    for (const auto& [flag, path] : all)
      if (!path.empty() && is_exported_cbf_name(path) && fs::weakly_canonical(fs::path(path), ec).parent_path() == dir)
        return fail(path, "--export-cbf", "the exported subproblems would overwrite the " + flag + " file");
  }
  return true;
}

std::string hz(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}

// Line of the header of a CSV file that the strict readers accepted; its data row k (0-based) is on
// line header + 1 + k (csv.h: no blank or comment lines between the data rows).
std::size_t csv_header_line(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::string line;
  std::size_t n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (line.find_first_not_of(" \t\r") != std::string::npos && line[0] != '#') return n;
  }
  return 0;
}

// The design's requirements on the data that the generic readers cannot know, checked here where the
// file names are known (design_peak_filter would reject the same with a message that names no file).
void check_design_data(const DesignArgs& a, const sd::DesignInput& in, const sd::Options& options,
                       const sd::KeyLines& config_lines) {
  const int ax = static_cast<int>(in.axis);
  for (std::size_t k = 0; k < in.plant.size(); ++k)
    for (int m = 0; m < scantwin::kNumAxes; ++m)
      if (!(std::abs(in.plant.P[k](m, m)) > 0.0)) {
        const std::string col = "P_" + scantwin::axis_name(m) + "_" + scantwin::axis_name(m);
        throw io::DataError(a.plant, csv_header_line(a.plant) + 1 + k,
                            col + " is zero at " + hz(in.plant.freq_hz[k]) +
                                " Hz (the interaction matrix, eq. 16, divides by it)");
      }
  if (!a.disturbance.empty()) {
    bool any = false;
    for (const auto& d : in.disturbance->amplitude) any = any || d(ax) > 0.0;
    if (!any)
      throw io::DataError(a.disturbance, csv_header_line(a.disturbance),
                          "column '" + scantwin::axis_name(ax) + "' (the designed axis) is zero at every frequency point");
  } else {
    bool moves = false;
    for (const auto& r : in.errors.regions)
      moves = moves || (r.error.row(ax).array() != r.error(ax, 0)).any();
    if (!moves)
      throw io::DataError(a.errors, csv_header_line(a.errors),
                          "column '" + scantwin::axis_name(ax) +
                              "' (the designed axis) is constant in every region: its disturbance spectrum is zero");
  }
  if (!in.omega_rad_s && options.peak_band_hz) {
    const auto [lo, hi] = *options.peak_band_hz;
    bool inside = false;
    for (double f : in.plant.freq_hz) inside = inside || (f >= lo && f <= hi);
    if (!inside) {
      const auto it = config_lines.find("peak_band_hz");
      throw io::DataError(a.config, it == config_lines.end() ? 0 : it->second,
                          "key 'peak_band_hz': [" + hz(lo) + ", " + hz(hi) +
                              "] Hz holds no FRF point of " + a.plant + " (" + hz(in.plant.freq_hz.front()) +
                              " .. " + hz(in.plant.freq_hz.back()) + " Hz)");
    }
  }
}

// --mat: the inputs and the result (filter.json's content) as MAT v7.3; written after filter.json.
bool write_mat_file(const DesignArgs& a, const sd::DesignInput& in, const sd::DesignResult& result) {
  namespace mat = scantwin::io::mat;
  nlohmann::json sources = {{"plant", a.plant}, {"controller", a.controller}, {"errors", a.errors}};
  if (!a.disturbance.empty()) sources["disturbance"] = a.disturbance;
  if (!a.config.empty()) sources["config"] = a.config;
  const mat::DesignMatInput m{&in.plant, &in.controller, &in.errors, in.disturbance ? &*in.disturbance : nullptr,
                              a.axis, in.omega_rad_s, sources};
  try {
    mat::write_design_mat(a.mat, m, sd::result_to_json(result));
  } catch (const std::exception& e) {
    std::cerr << a.mat << ":0: --mat: " << one_line(e.what()) << "\n";
    return false;
  }
  return true;
}

int run_design(const DesignArgs& a, CLI::App& cmd) {
  // Flags first (exit 2 before reading anything).
  // --axis x or a list x,y,tz (several axes: each designed, then the MIMO loop with all of them checked).
  std::vector<int> axes;
  {
    std::stringstream list(a.axis);
    std::string name;
    while (std::getline(list, name, ',')) {
      const auto ax = scantwin::axis_index(name);
      if (!ax) {
        std::cerr << "designer: --axis: unknown axis '" << name << "' (expected one of x y tz z tx ty, or a list x,y)\n";
        return 2;
      }
      if (std::find(axes.begin(), axes.end(), *ax) != axes.end()) {
        std::cerr << "designer: --axis: axis '" << name << "' given twice\n";
        return 2;
      }
      axes.push_back(*ax);
    }
    if (axes.empty()) {
      std::cerr << "designer: --axis: no axis given (expected one of x y tz z tx ty, or a list x,y)\n";
      return 2;
    }
  }
  const std::optional<int> axis = axes.front();
  const bool omega_given = cmd.count("--omega") > 0;
  if (omega_given && !(std::isfinite(a.omega) && a.omega > 0.0)) {
    std::cerr << "designer: --omega: must be a finite frequency > 0 rad/s (got " << a.omega << ")\n";
    return 2;
  }
  if (a.report != "brief" && a.report != "full" && a.report != "none") {
    std::cerr << "designer: --report: expected brief, full or none (got '" << a.report << "')\n";
    return 2;
  }
  std::optional<int> filters;
  if (cmd.count("--filters") > 0 && !(filters = parse_filters_flag(a.filters))) return 2;
  if (!check_output_paths(a)) return 2;

  sd::Options options;
  sd::KeyLines config_lines;
  sd::DesignInput in;
  in.axis = *axis;
  if (omega_given) in.omega_rad_s = a.omega;
  try {
    if (!a.config.empty()) options = sd::load_design_yaml(a.config, {}, &config_lines);
    in.plant = io::read_plant_csv(a.plant);
    const io::GridCheck grid{&in.plant.freq_hz, a.plant};
    in.controller = io::read_controller_csv(a.controller, grid);
    in.errors = io::read_errors_csv(a.errors);
    if (!a.disturbance.empty()) in.disturbance = io::read_disturbance_csv(a.disturbance, grid);
    for (int ax : axes) {
      in.axis = ax;
      check_design_data(a, in, options, config_lines);
    }
    in.axis = axes.front();
    if (filters) options.cascade.filters = *filters;
    if (a.tune_omega) options.cascade.tune_omega = true;
    if (a.compensator) options.cascade.compensator = true;
  } catch (const io::DataError& e) {
    std::cerr << one_line(e.what()) << "\n";
    return 2;
  }
  // --omega where the FRF has no point (1e12 or 1e-300 rad/s) would "design" a filter the data say
  // nothing about: its alpha is the no-filter value. Refused as the caller's mistake.
  if (omega_given) {
    const double lo = 2.0 * M_PI * in.plant.freq_hz.front(), hi = 2.0 * M_PI * in.plant.freq_hz.back();
    if (!(a.omega >= lo && a.omega <= hi)) {
      std::cerr << "designer: --omega " << a.omega << " rad/s (" << a.omega / (2.0 * M_PI)
                << " Hz) is outside the FRF points of " << a.plant << " (" << in.plant.freq_hz.front() << " .. "
                << in.plant.freq_hz.back() << " Hz = " << lo << " .. " << hi << " rad/s)\n";
      return 2;
    }
  }

  sd::DesignHooks hooks;
  if (!a.export_cbf.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(a.export_cbf, ec);
    if (ec || !std::filesystem::is_directory(a.export_cbf)) {
      std::cerr << a.export_cbf << ":0: --export-cbf: cannot create directory (" << ec.message() << ")\n";
      return 2;
    }
    hooks.on_subproblem = [dir = a.export_cbf](const sd::Subproblem& sp, int step, int it) {
      char name[64];
      std::snprintf(name, sizeof name, "step%03d_ccp%03d.cbf", step, it);
      scantwin::socp::write_cbf(sp.problem, (std::filesystem::path(dir) / name).string());
    };
  }

  sd::DesignResult result;
  std::optional<sd::MultiAxisResult> multi;  // several axes, or a cascade: with the MIMO check
  try {
    if (axes.size() == 1 && !options.cascade.enabled()) {
      result = sd::design_peak_filter(in, options, hooks);  // the paper's design, exactly as before
    } else {
      if (axes.size() > 1 && omega_given) {
        std::cerr << "designer: --omega: applies to one axis only (got --axis " << a.axis << ")\n";
        return 2;
      }
      multi = sd::design_axes(in, axes, options, hooks);
      result = multi->axes.front();
    }
  } catch (const std::invalid_argument& e) {  // inconsistent input data (grids, zero spectrum, ...)
    std::cerr << "designer: " << one_line(e.what()) << "\n";
    return 2;
  }
  bool all_feasible = result.feasible();
  std::string infeasible_reason = result.reason;
  if (multi) {
    for (const sd::DesignResult& r : multi->axes)
      if (!r.feasible() && all_feasible) {
        all_feasible = false;
        infeasible_reason = "axis " + scantwin::axis_name(r.axis) + ": " + r.reason;
      }
    // A set of filters whose MIMO loop is not shown stable is never offered for application.
    if (all_feasible && !multi->mimo.stable()) {
      all_feasible = false;
      infeasible_reason = multi->mimo.summary();
    }
  }
  // filter.json and the report appear together or not at all (io::StagedFiles): a report that cannot be
  // written leaves no filter.json behind either.
  io::StagedFiles files;
  std::string writing = a.out;
  try {
    files.stage(a.out, (multi ? sd::multi_result_to_json(*multi, all_feasible, infeasible_reason)
                              : sd::result_to_json(result)).dump(2) + "\n");
    if (!a.html.empty()) {
      namespace rp = scantwin::report;
      writing = a.html;
      const rp::ReportSources src{a.plant, a.controller, a.errors, a.disturbance, a.out, a.config, ""};
      // Several axes or a cascade: every axis' cascade, its stages and eq. 29 with all of them.
      files.stage(a.html, rp::render_html_report(multi ? rp::make_report_input(in, options, *multi, src)
                                                       : rp::make_report_input(in, options, result, src)));
    }
    files.commit();
  } catch (const std::exception& e) {
    std::cerr << writing << ":0: cannot write " << (writing == a.out ? "the result" : "the report") << ": "
              << one_line(e.what()) << "\n";
    return 2;
  }
  if (!a.mat.empty() && !write_mat_file(a, in, result)) return 2;
  const std::vector<sd::DesignResult> shown = multi ? multi->axes : std::vector<sd::DesignResult>{result};
  for (const sd::DesignResult& r : shown) {
    if (a.report == "brief") std::cout << r.brief_report() << "\n";
    if (a.report == "full") std::cout << r.full_report();
  }
  if (multi && a.report != "none") std::cout << multi->mimo.summary() << "\n";
  if (!all_feasible) {
    std::cerr << "designer: infeasible: " << one_line(infeasible_reason) << "\n";
    return 3;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  // A write past the file size limit (ulimit -f) fails with EFBIG instead of killing the process with
  // SIGXFSZ, so the staged temporary files are removed and the error is one line.
  std::signal(SIGXFSZ, SIG_IGN);
  try {
    // `designer serve ...` has its own flags (serve_command.h); argv[0] becomes "serve".
    if (argc >= 2 && std::string(argv[1]) == "serve") return sd::run_designer_serve(argc - 1, argv + 1);
    if (argc >= 2 && std::string(argv[1]) == "request") return sd::run_designer_request(argc - 1, argv + 1);
    // `designer report ...` has its own flags (designer/app/report_command.h).
    if (argc >= 2 && std::string(argv[1]) == "report") return scantwin::report::run_report_command(argc - 1, argv + 1);
    CLI::App app{"ScanTwin data-based peak-filter designer (FRF data + scan errors -> peak filter F(s) of eq. 1)"};
    app.require_subcommand(1);
    app.set_version_flag("--version", std::string("designer ") + sd::version());
    app.footer(
        "Exit status: 0 designed / SOCP solved; 2 bad file or flag (one line on stderr: FILE:LINE: problem; no output "
        "file); 3 no feasible filter (filter.json with feasible=false, reason on stderr) or SOCP not solved; 1 internal "
        "error.");

    DesignArgs d;
    CLI::App* design = app.add_subcommand("design", "Design a peak filter for one axis (bisection on alpha + CCP)");
    design->add_option("--plant", d.plant, "plant FRF P, plant.csv (data-formats.md)")->required();
    design->add_option("--controller", d.controller, "controller FRF C, controller.csv, same frequency points")->required();
    design->add_option("--errors", d.errors, "scan error record without the filter, errors.csv")->required();
    design->add_option("--disturbance", d.disturbance,
                       "disturbance spectrum |d| on the FRF points, disturbance.csv (default: estimated from "
                       "--errors by eq. 10, Hann-windowed DTFT at the FRF points, averaged over regions)");
    design->add_option("--axis", d.axis,
                       "axis to design: x y tz z tx ty, or a list x,y (each axis designed, then the full MIMO loop "
                       "with all of them checked: generalized Nyquist on det(I + P C F), min singular value)")
        ->required();
    design->add_option("--omega", d.omega,
                       "peak frequency omega in rad/s (default: FRF point of the largest region-averaged error "
                       "amplitude, refined by a parabola in log-log)");
    design->add_option("--config", d.config,
                       "design.yaml: gm_db (4, at most 40), pm_deg (20), beta (2), rho_ini (0.01), eta_ini (0.001), alpha_min/"
                       "alpha_max (automatic), alpha_stop_ratio (1.01), gershgorin_band ([0.5, 2]), peak_band_hz "
                       "(whole grid), ccp_tol (1e-6, >= 1e-14), ccp_max_iterations (100, <= 1000), constraint_margin (1e-7), global_seed (true: after the "
                       "bisection from rho_ini/eta_ini, scan a 20 x 20 grid of (rho, rho/eta) and bisect again from its best "
                       "point if it supports a larger alpha; the larger result is kept)");
    design->add_option("--filters", d.filters,
                       "peak filters on the axis, designed jointly on eqs. 19-22 of the whole cascade: 1 (default, the "
                       "paper's one filter) .. 4, or auto (add filters while alpha rises by more than alpha_stop_ratio)");
    design->add_flag("--tune-omega", d.tune_omega, "tune every peak's omega within +-omega_band (5 %) of its line");
    design->add_flag("--compensator", d.compensator,
                     "add one lead/lag (1 + s/w_z)/(1 + s/w_p) to the cascade, designed with the peaks");
    design->add_option("--export-cbf", d.export_cbf, "write every SOCP subproblem as CBF into this directory");
    design->add_option("--report", d.report, "what to print on stdout: brief (default), full, none");
    design->add_option("--html", d.html, "also write the self-contained HTML design report (inline SVG) here (with --out: both or "
                    "neither are written)");
    design->add_option("--mat", d.mat, "also write the design's inputs (freq_hz, P, C, errors, d) and result (filter.json's "
                       "content) as a MAT v7.3 file (MATLAB load(), h5py; docs/data-formats.md \"design.mat\")");
    design->add_option("--out", d.out, "result filter.json (written atomically; feasible=false when infeasible)")->required();

    std::string cbf_file;
    bool cbf_json = false, cbf_verbose = false;
    double cbf_tol = 0.0;  // 0: the solver's defaults
    scantwin::socp::Settings cbf_settings;
    CLI::App* solve = app.add_subcommand("solve-cbf", "Solve one SOCP in CBF format with our interior-point solver");
    solve->add_option("FILE", cbf_file, "problem in Conic Benchmark Format (CBF v3)")->required();
    solve->add_flag("--json", cbf_json,
                    "print the result as one JSON object: status, objective, dual_objective, iterations, solve_time_s, "
                    "primal_residual, dual_residual, gap, relative_gap, feastol, abstol, reltol, linear_solves, "
                    "refinement_steps, x");
    solve->add_option("--tol", cbf_tol,
                      "feastol = abstol = reltol of the full-accuracy stop (default 1e-8, as ECOS's defaults; e.g. 1e-6 "
                      "to compare with ECOS at 1e-6)");
    solve->add_option("--max-iterations", cbf_settings.max_iterations, "iteration limit (default 100)");
    solve->add_flag("--verbose", cbf_verbose,
                    "per-iteration log of the scaled problem (pcost, dcost, gap, pres, dres, kappa/tau, mu, step, "
                    "refinement steps so far); on stderr with --json, else on stdout before the summary");

    app.add_subcommand("serve", "the designer as a DDS process (designer serve --help)");
    app.add_subcommand("request", "ask a running `designer serve` to design again now (designer request --help)");
    app.add_subcommand("report", "HTML report of a design: sensitivity, Nyquist, errors, spectra, RMS (designer report --help)");

    if (const auto rc = scantwin::cli::parse(app, argc, argv, "designer")) return *rc;
    if (*design) return run_design(d, *design);
    if (*solve) {
      if (solve->count("--tol")) {
        cbf_settings.feastol = cbf_settings.abstol = cbf_settings.reltol = cbf_tol;
        // The reduced-accuracy stop is never tighter than the full one.
        cbf_settings.feastol_inacc = std::max(cbf_settings.feastol_inacc, cbf_tol);
        cbf_settings.abstol_inacc = std::max(cbf_settings.abstol_inacc, cbf_tol);
        cbf_settings.reltol_inacc = std::max(cbf_settings.reltol_inacc, cbf_tol);
        if (!(cbf_tol > 0.0) || !(cbf_tol < 1.0)) {
          std::cerr << "designer solve-cbf: --tol " << cbf_tol << ": must be in (0, 1)\n";
          return 2;
        }
      }
      if (cbf_settings.max_iterations < 0) {
        std::cerr << "designer solve-cbf: --max-iterations " << cbf_settings.max_iterations << ": must be >= 0\n";
        return 2;
      }
      cbf_settings.verbose = cbf_verbose;
      cbf_settings.validate();  // every field set above is in range: a throw here is an internal error
      // The file is read once by the CBF reader (a pipe cannot be read twice); its errors are one line.
      return scantwin::socp::solve_cbf_command(cbf_file, cbf_json, cbf_settings, std::cout, std::cerr);
    }
    return 2;
  } catch (...) {  // every input is checked where it is read: what gets here is an internal error
    return scantwin::cli::exit_status("designer", std::current_exception(), scantwin::cli::Escapes::internal);
  }
}
