// stage_sim: the twin process.
//   stage_sim export --scenario FILE --out DIR   offline data set (stage_sim/export.h)
//   stage_sim serve ...                          the twin as a DDS process (stage_sim/serve_command.h)
// Exit status: 0 success, 2 bad flag / bad input file (one line on stderr), 1 internal failure.
#include <CLI/CLI.hpp>

#include <csignal>
#include <cstdio>
#include <exception>
#include <string>

#include "idl/app/cli.h"
#include "stage_sim/app/export.h"
#include "stage_sim/app/serve_command.h"

namespace scantwin::stage_sim {
const char* version();
}

namespace {

struct Config {
  std::string command;
  scantwin::stage_sim::ExportOptions export_options;
};

int run(const Config& c) {
  using namespace scantwin;
  if (c.command == "export") {
    const stage_sim::ExportSummary s = stage_sim::run_export(c.export_options);
    std::fprintf(stderr,
                 "stage_sim: wrote %s (identification %.0f s simulated in %.2f s, scan %.0f s in %.2f s; "
                 "x RMS %.2f count)\n",
                 s.out_dir.c_str(), s.identification_simulated_s, s.identification_wall_s, s.scan_simulated_s,
                 s.scan_wall_s, s.rms_count[0]);
    return 0;
  }
  throw std::logic_error("no command");
}

}  // namespace

int main(int argc, char** argv) {
  // A write past the file size limit (ulimit -f) fails with EFBIG instead of killing the process with
  // SIGXFSZ: the export's temporary directory is then removed and the error is one line.
  std::signal(SIGXFSZ, SIG_IGN);
  // `serve` has its own flags and parser (stage_sim/serve_command.h) and maps its own bad input.
  if (argc > 1 && std::string(argv[1]) == "serve") {
    try {
      return scantwin::stage_sim::run_stage_sim_serve(argc - 1, argv + 1);
    } catch (...) {
      return scantwin::cli::exit_status("stage_sim", std::current_exception(), scantwin::cli::Escapes::internal);
    }
  }
  Config cfg;
  CLI::App app{"ScanTwin stage_sim: digital twin of the 6-DOF scan stage (also: `stage_sim serve --help`)"};
  app.set_version_flag("--version", std::string(scantwin::stage_sim::version()));
  app.require_subcommand(1);
  CLI::App* ex = app.add_subcommand(
      "export",
      "Run the FRF identification experiment and one scan without a peak filter; write plant.csv "
      "(measured FRF), plant_model.csv (analytic FRF), controller.csv, errors.csv and scenario.resolved.yaml into DIR");
  ex->add_option("--scenario", cfg.export_options.scenario_file, "scenario YAML file (e.g. scenarios/paper_x_axis.yaml)")
      ->required();
  ex->add_option("--out", cfg.export_options.out_dir, "output directory (created; files appear only on success)")
      ->required();
  bool quiet = false;
  ex->add_flag("--quiet", quiet, "no progress lines on stderr");
  if (const auto rc = scantwin::cli::parse(app, argc, argv, "stage_sim")) return *rc;
  if (ex->parsed()) cfg.command = "export";
  cfg.export_options.progress = !quiet;
  return scantwin::cli::guarded("stage_sim", [&] { return run(cfg); });
}
