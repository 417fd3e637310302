#include "designer/app/report_command.h"

#include <CLI/CLI.hpp>

#include <ctime>
#include <iostream>
#include <optional>

#include "designer/core/options.h"
#include "designer/io/design_yaml.h"
#include "designer/report/report.h"
#include "idl/app/cli.h"
#include "twin/format.h"
#include "twin/io/data_files.h"
#include "twin/io/output_paths.h"

namespace scantwin::report {

namespace {
using cli::one_line;
}  // namespace

int run_report_command(int argc, char** argv) { return run_report_command(argc, argv, std::cout, std::cerr); }

int run_report_command(int argc, char** argv, std::ostream& out, std::ostream& err) {
  try {
    CLI::App app{"HTML report (inline SVG, self-contained) of a peak-filter design: sensitivity, Nyquist with circle "
                 "condition and Gershgorin bands, error per region before/after, spectra, RMS per axis",
                 "designer report"};
    std::string plant, controller, errors, disturbance, config, filter, axis, measured, title, path;
    app.add_option("--plant", plant, "plant FRF P, plant.csv")->required();
    app.add_option("--controller", controller, "controller FRF C, controller.csv (same frequency points)")->required();
    app.add_option("--errors", errors, "scan errors without the filter, errors.csv")->required();
    app.add_option("--disturbance", disturbance, "|d| on the FRF points, disturbance.csv (default: eq. 10 estimate)");
    app.add_option("--config", config, "design.yaml used for the design (g_m, Phi_m, beta, Gershgorin band)");
    app.add_option("--filter", filter, "filter.json written by `designer design`")->required();
    app.add_option("--axis", axis, "designed axis x y tz z tx ty (default: the filter file's)");
    app.add_option("--measured", measured,
                   "errors.csv measured WITH the filter (same regions); default: the eq. 29 prediction");
    app.add_option("--title", title, "page title");
    app.add_option("--out", path, "report.html (written atomically)")->required();
    try {
      app.parse(argc, argv);
    } catch (const CLI::CallForHelp& e) {
      out << app.help();
      return 0;
    } catch (const CLI::ParseError& e) {
      err << "designer report: " << one_line(e.what()) << " (see designer report --help)\n";
      return 2;
    }

    // Checked before anything is read: --out naming an input would overwrite it with HTML.
    if (const std::string problem = io::check_output_paths(
            {{"--plant", plant}, {"--controller", controller}, {"--errors", errors}, {"--disturbance", disturbance},
             {"--config", config}, {"--filter", filter}, {"--measured", measured}},
            {{"--out", path}});
        !problem.empty()) {
      err << problem << "\n";
      return 2;
    }
    designer::Options options;
    designer::DesignInput in;
    io::FilterResultFile f;
    std::optional<ScanRecord> after;
    try {
      if (!config.empty()) options = designer::load_design_yaml(config);
      f = io::read_filter_json(filter);
      in.plant = io::read_plant_csv(plant);
      const io::GridCheck grid{&in.plant.freq_hz, plant};
      in.controller = io::read_controller_csv(controller, grid);
      in.errors = io::read_errors_csv(errors);
      if (!disturbance.empty()) in.disturbance = io::read_disturbance_csv(disturbance, grid);
      if (!measured.empty()) after = io::read_errors_csv(measured);
    } catch (const io::DataError& e) {
      err << one_line(e.what()) << "\n";
      return 2;
    }
    const auto filter_axis = axis_index(f.axis);
    if (!filter_axis) {
      err << filter << ":0: axis '" << f.axis << "' is not one of x y tz z tx ty\n";
      return 2;
    }
    if (!axis.empty()) {
      const auto a = axis_index(axis);
      if (!a) {
        err << "designer report: --axis: unknown axis '" << axis << "' (expected one of x y tz z tx ty)\n";
        return 2;
      }
      if (*a != *filter_axis) {
        err << filter << ":0: the filter is for axis '" << f.axis << "', --axis is '" << axis << "'\n";
        return 2;
      }
    }
    in.axis = *filter_axis;
    in.omega_rad_s = f.filter.omega_rad_s;

    ReportInput r;
    try {
      ReportSources src{plant, controller, errors, disturbance, filter, config, measured};
      r = make_report_input(in, options, f, src, after ? &*after : nullptr);
    } catch (const std::invalid_argument& e) {
      err << "designer report: " << one_line(e.what()) << "\n";
      return 2;
    }
    if (!title.empty()) r.title = title;
    r.generated_utc = format_utc(std::time(nullptr), "%Y-%m-%d %H:%M UTC");
    try {
      write_html_report(r, path);
    } catch (const std::invalid_argument& e) {
      err << "designer report: " << one_line(e.what()) << "\n";
      return 2;
    } catch (const std::runtime_error& e) {
      err << path << ":0: cannot write the report: " << one_line(e.what()) << "\n";
      return 2;
    }
    out << "report: " << path << " (axis " << f.axis << ", " << after_label(r.after_kind) << ")\n";
    return 0;
  } catch (const std::exception& e) {
    err << "designer report: internal error: " << one_line(e.what()) << "\n";
    return 1;
  }
}

}  // namespace scantwin::report
