// `monitor`: watches a ScanTwin DDS domain, prints the RMS per scan live and writes a
// report folder at the end. Node logic: monitor/monitor_node.h.
//
//   monitor [--domain D] [--dds-profiles FILE] [--scans N] [--after-filter M] [--timeout S]
//           [--out DIR] [--resume] [--quiet]
//
// Exit status: 0 done (or stopped by SIGINT/SIGTERM), 3 timed out, 2 bad flag, 1 DDS setup failure.
#include <CLI/CLI.hpp>
#include <cstdio>

#include "idl/fastdds/dds_cli.h"
#include "monitor/node/monitor_node.h"

namespace {

using namespace scantwin;

struct Config {
  cli::DdsFlags dds;
  monitor::MonitorOptions node;
};

}  // namespace

int main(int argc, char** argv) {
  Config c;
  CLI::App app{"ScanTwin monitor: RMS tracking error per axis, region and scan, before/after each filter change"};
  cli::add_dds_flags(app, c.dds, "no live table");
  app.add_option("--scans", c.node.scans, "stop after this many complete scans (default 0: until SIGINT/SIGTERM)");
  app.add_option("--after-filter", c.node.scans_with_filter, "... of which at least this many with a filter set active");
  app.add_option("--timeout", c.node.timeout_s, "give up after this many seconds (exit 3; 0 = never)");
  app.add_option("--out", c.node.out_dir, "report folder (report.json and CSV files) written at the end");
  app.add_flag("--resume", c.node.resume,
               "continue the record OUT/record.jsonl of a monitor that ended (twin run restarts it so)");
  if (const auto rc = cli::parse(app, argc, argv, "monitor")) return *rc;
  c.node.live_table = !c.dds.quiet;
  const net::FastDdsBusOptions bo = cli::bus_options(c.dds, "monitor");
  return net::run_application("monitor", [&] {
    c.node.validate();
    return std::make_unique<net::NodeApplication<monitor::MonitorNode>>(bo, c.node);
  });
}
