// `twin`: the launcher of the distributed twin; see monitor/launcher/launcher.h.
//
//   twin run SCENARIO [--scans N] [--after-filter M] [--timeout S] [--run-dir DIR] [--domain D]
//                     [--speed X|max] [--repeat-disturbance] [--design-config design.yaml]
//                     [--no-expectations] [--expect-improvement R] [--expect-prediction R]
//                     [--expect-omega R] [--grace S] [--stage-sim EXE] [--designer EXE] [--monitor EXE]
//                     [--security DIR | --insecure] [--http [ADDR:]PORT [--http-allow-remote]]
//   twin security init DIR [--days N]                      (a run's DDS-Security PKI, monitor/launcher/security_pki.h)
//   twin regress [DIR or FILES] [--jobs 2] [--junit FILE]   (scenario suite, monitor/regress.h)
#include <CLI/CLI.hpp>
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <filesystem>

#include "idl/app/cli.h"
#include "idl/app/data_dirs.h"
#include "idl/app/node_app.h"
#include "monitor/app/live_http.h"
#include "monitor/launcher/launcher.h"
#include "monitor/launcher/security_pki.h"
#include "monitor/regress/regress.h"

namespace {

// The sibling executables: next to this program first (the installed layout, bin/), then this build
// tree's layout (build/<folder>/<name>), then the path built in. Next to itself first: an installed or
// extracted copy never runs a build tree's executables by accident.
std::string default_exe(const char* built, const char* name) {
  const auto self = scantwin::app::executable_dir();
  if (!self.empty()) {
    const auto side = self / name;
    if (access(side.c_str(), X_OK) == 0) return side.string();
    const auto tree = self.parent_path() / name / name;
    if (access(tree.c_str(), X_OK) == 0) return tree.string();
  }
  return built;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace scantwin::monitor;
  LauncherOptions o;
  o.stage_sim_exe = default_exe(SCANTWIN_STAGE_SIM_EXE, "stage_sim");
  o.designer_exe = default_exe(SCANTWIN_DESIGNER_EXE, "designer");
  o.monitor_exe = default_exe(SCANTWIN_MONITOR_EXE, "monitor");
  if (argc >= 2 && std::string(argv[1]) == "regress") return regress_main(argc - 1, argv + 1, o);  // own options
  if (argc >= 2 && std::string(argv[1]) == "security") return security_main(argc - 1, argv + 1);  // twin security init DIR
  CLI::App app{"ScanTwin launcher: the distributed twin (stage_sim serve, designer serve, monitor) on Fast DDS"};
  app.footer("Also: twin regress [DIR or FILES] [--jobs 2] [--junit FILE]: the scenario suite (twin regress --help);\n"
             "      twin security init DIR: a DDS-Security PKI for `twin run --security DIR` (twin security --help)");
  app.require_subcommand(1);
  CLI::App* run = app.add_subcommand("run", "Run a scenario end to end on a private DDS domain and check the result");
  run->add_option("SCENARIO", o.scenario_file, "scenario YAML, or the name of an installed one (e.g. scenarios/paper_x_axis.yaml or paper_x_axis)")->required();
  run->add_option("--scans", o.scans, "complete scans to wait for (default 3)");
  run->add_option("--after-filter", o.after_filter, "... of which with the designed filter active (default 1)");
  run->add_option("--timeout", o.timeout_s, "seconds to wait for the scans (default 1800)");
  run->add_option("--run-dir", o.run_dir, "run folder for logs and the report, made if missing; refused if it holds a run (default: a new runs/<scenario>-<UTC time in ms>[-N])");
  run->add_option("--domain", o.domain, "DDS domain id; refused while another run on this machine holds it (default: the first free id from 100 + pid % 100)");
  run->add_option("--security", o.security_dir, "DDS-Security with this PKI folder (twin security init DIR) (default: a new PKI in RUN/security)");
  run->add_option("--run-id", o.run_id, "the run id written into every sample (default: a new random one)");
  run->add_flag("--insecure", o.insecure, "DDS-Security off (explicit opt-out): any participant on the domain is heard");
  run->add_option("--speed", o.speed, "twin speed: simulated s per wall s, or 'max' (default)");
  run->add_flag("--repeat-disturbance", o.repeat_disturbance, "every scan with the same disturbance realization");
  run->add_option("--extra-readers", o.extra_error_readers, "error-stream readers besides designer and monitor (e.g. your own subscriber): the twin waits for them too before scan 1 (default 0)");
  run->add_option("--design-config", o.design_config, "design.yaml for the designer (default: the scenario's own design: block, if it has one)");
  bool no_expect = false;
  run->add_flag("--no-expectations", no_expect, "report only; do not check the acceptance expectations");
  run->add_option("--expect-improvement", o.expect.min_x_improvement, "minimum relative x RMS reduction (default 0.15)");
  run->add_option("--expect-prediction", o.expect.prediction_tolerance, "x RMS vs eq. 29 prediction tolerance (default 0.10)");
  run->add_option("--expect-omega", o.expect.omega_tolerance, "filter vs dominant x error frequency tolerance (default 0.10)");
  run->add_option("--grace", o.grace_s, "seconds between SIGTERM and SIGKILL when stopping a process (default 60)");
  run->add_option("--max-restarts", o.restart.max_restarts, "restarts per process that ends before the run does (default 3)");
  run->add_option("--restart-backoff", o.restart.backoff_s, "seconds before the first restart, doubling after (default 1)");
  std::string http;
  run->add_option("--http", http,
                  "the monitor serves the live page (read-only) on [ADDR:]PORT, e.g. 8080 = 127.0.0.1:8080 "
                  "(docs/live-monitor.md)");
  run->add_flag("--http-allow-remote", o.http_allow_remote,
                "allow a non-loopback --http address (the page shows this machine's controller state to anyone "
                "who reaches it)");
  run->add_option("--stage-sim", o.stage_sim_exe, "stage_sim executable");
  run->add_option("--designer", o.designer_exe, "designer executable");
  run->add_option("--monitor", o.monitor_exe, "monitor executable");
  if (const auto rc = scantwin::cli::parse(app, argc, argv, "twin")) return *rc;
  o.expect.enabled = !no_expect;
  // A bare name (paper_x_axis) is looked up among the installed scenarios (idl/app/data_dirs.h).
  o.scenario_file = scantwin::app::resolve_scenario(o.scenario_file, SCANTWIN_SOURCE_DIR, SCANTWIN_BUILD_TREE);
  if (const int rc = scantwin::cli::guarded("twin run", [&] {
        o.validate();
        if (!http.empty()) {
          const HttpEndpoint ep = parse_http_endpoint(http, o.http_allow_remote);
          if (ep.port == 0) throw std::invalid_argument("--http " + http + ": port 0 (any free port) is for monitor --http; give a port");
          check_http_endpoint_free(ep);  // taken now: one line here rather than a monitor that dies
          o.http = http;
          std::fprintf(stderr, "twin run: live page on %s (served by the monitor while the run lasts)%s\n", ep.url().c_str(),
                       ep.loopback ? "" : "; warning: not a loopback address");
        } else if (o.http_allow_remote) {
          throw std::invalid_argument("--http-allow-remote without --http");
        }
        return 0;
      }))
    return rc;
  scantwin::net::StopSignalWatcher signals;
  std::atomic<bool> stop{false};
  signals.on_stop([&] { stop.store(true); });
  try {
    const int rc = run_twin(o, &stop);
    signals.on_stop(nullptr);
    return rc;
  } catch (const std::exception& e) {
    signals.on_stop(nullptr);
    std::fprintf(stderr, "twin run: error: %s\n", e.what());
    return 1;
  }
}
