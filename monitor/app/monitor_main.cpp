// `monitor`: watches a ScanTwin DDS domain (issue 4), prints the RMS per scan live and writes a
// report folder at the end. Node logic: monitor/monitor_node.h.
//
//   monitor [--domain D] [--dds-profiles FILE] [--scans N] [--after-filter M] [--timeout S]
//           [--out DIR] [--quiet]
//
// Exit status: 0 done (or stopped by SIGINT/SIGTERM), 3 timed out, 2 bad flag, 1 DDS setup failure.
#include <CLI/CLI.hpp>
#include <cstdio>

#include "idl/fastdds/fastdds_bus.h"
#include "monitor/node/monitor_node.h"

namespace {

using namespace scantwin;

struct Config {
  int domain = 0;
  std::string profiles;
  monitor::MonitorOptions node;
};

}  // namespace

int main(int argc, char** argv) {
  Config c;
  CLI::App app{"ScanTwin monitor: RMS tracking error per axis, region and scan, before/after each filter change"};
  app.add_option("--domain", c.domain, "DDS domain id 0..232 (default 0)");
  app.add_option("--dds-profiles", c.profiles, "Fast DDS XML profiles (default: the shipped idl/scantwin_dds_profiles.xml)");
  app.add_option("--scans", c.node.scans, "stop after this many complete scans (default 0: until SIGINT/SIGTERM)");
  app.add_option("--after-filter", c.node.scans_with_filter, "... of which at least this many with a filter set active");
  app.add_option("--timeout", c.node.timeout_s, "give up after this many seconds (exit 3; 0 = never)");
  app.add_option("--out", c.node.out_dir, "report folder (report.json and CSV files) written at the end");
  bool quiet = false;
  app.add_flag("--quiet", quiet, "no live table");
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "monitor: %s (see --help)\n", e.what());
    return 2;
  }
  c.node.live_table = !quiet;
  net::FastDdsBusOptions bo;
  bo.domain_id = c.domain;
  if (!c.profiles.empty()) bo.profiles_file = c.profiles;
  bo.participant_name = "monitor";
  return net::run_application("monitor", [&] {
    c.node.validate();
    return std::make_unique<net::NodeApplication<monitor::MonitorNode>>(bo, c.node);
  });
}
