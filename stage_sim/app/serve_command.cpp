#include "stage_sim/app/serve_command.h"

#include <CLI/CLI.hpp>
#include <cstdio>
#include <string>

#include "stage_sim/node/node_twin.h"
#include "stage_sim/scenario/scenario_yaml.h"
#include "idl/app/cli.h"
#ifdef SCANTWIN_HAVE_DDS
#include "idl/fastdds/dds_cli.h"
#endif

namespace scantwin::stage_sim {

namespace {

struct ServeConfig {
  std::string scenario_file;
  std::string speed = "max";
  cli::DdsFlags dds;
  TwinNodeOptions node;
};

}  // namespace

int run_stage_sim_serve(int argc, char** argv) {
  ServeConfig c;
  CLI::App app{"stage_sim serve: the twin on Fast DDS (identification -> FRF, then scan after scan)", "stage_sim serve"};
  app.add_option("--scenario", c.scenario_file, "scenario YAML (stage_sim/scenario_yaml.h)")->required();
  app.add_option("--speed", c.speed, "simulated seconds per wall second, or 'max' (default: max)");
  app.add_option("--scans", c.node.scans, "scans to run (default 0: until SIGINT/SIGTERM)");
  cli::add_dds_flags(app, c.dds, "no event lines on stderr");
  app.add_flag("--repeat-disturbance", c.node.repeat_disturbance,
               "every scan with the scenario's seed (default: seed + scan - 1, a new realization per scan)");
  auto* gm = app.add_option("--gm-db", c.node.safety.margins.gm_db,
                            "gain margin g_m a filter set must keep, dB (default: the scenario's operation.safety.gm_db, 4)");
  auto* pm = app.add_option("--pm-deg", c.node.safety.margins.pm_deg,
                            "phase margin Phi_m a filter set must keep, deg (default: the scenario's operation.safety.pm_deg, 20)");
  app.add_option("--wait-readers", c.node.wait_for_readers,
                 "before the first scan, wait up to 60 s for this many error-stream readers (default 0)");
  app.add_option("--wait-reader-roles", c.node.wait_for_roles,
                 "... among them a reader of each of these participants, by name (e.g. designer,monitor)")
      ->delimiter(',');
  app.add_option("--state", c.node.state_file,
                 "state file: the accepted filter set and scan counter are kept there, a restarted twin resumes from it");
  app.add_option("--chunk-samples", c.node.chunk_samples, "samples per error chunk (default 1000, max 1024)");
  if (const auto rc = cli::parse(app, argc, argv, "stage_sim serve")) return *rc;
  c.node.verbose = !c.dds.quiet;
  if (c.speed == "max") {
    c.node.speed = 0.0;
  } else {
    try {
      std::size_t pos = 0;
      c.node.speed = std::stod(c.speed, &pos);
      if (pos != c.speed.size() || !(c.node.speed > 0.0)) throw std::invalid_argument("");
    } catch (const std::exception&) {
      std::fprintf(stderr, "stage_sim serve: --speed: expected 'max' or a number > 0, got '%s'\n", c.speed.c_str());
      return 2;
    }
  }
#ifndef SCANTWIN_HAVE_DDS
  (void)gm;
  (void)pm;
  std::fprintf(stderr, "stage_sim serve: this build has no DDS (configure with -DSCANTWIN_WITH_DDS=ON)\n");
  return 2;
#else
  twin::Scenario scenario;
  const int rc = cli::guarded("stage_sim serve", [&] {
    scenario = load_scenario_file(c.scenario_file);
    if (gm->count() == 0) c.node.safety.margins.gm_db = scenario.operation.safety.gm_db;
    if (pm->count() == 0) c.node.safety.margins.pm_deg = scenario.operation.safety.pm_deg;
    c.node.validate();
    return 0;
  });
  if (rc != 0) return rc;
  const net::FastDdsBusOptions bo = cli::bus_options(c.dds, "stage_sim");
  return net::run_application("stage_sim serve", [&] {
    return std::make_unique<net::NodeApplication<TwinNode>>(bo, std::move(scenario), c.node);
  });
#endif
}

}  // namespace scantwin::stage_sim
