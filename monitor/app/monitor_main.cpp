// `monitor`: watches a ScanTwin DDS domain, prints the RMS per scan live and writes a
// report folder at the end. Node logic: monitor/node/monitor_node.h; the live page over HTTP
// (--http): monitor/app/live_http.h, docs/live-monitor.md.
//
//   monitor [--domain D] [--dds-profiles FILE] [--scans N] [--after-filter M] [--timeout S]
//           [--out DIR] [--resume] [--quiet] [--http [ADDR:]PORT [--http-allow-remote]]
//
// Exit status: 0 done (or stopped by SIGINT/SIGTERM), 3 timed out, 2 bad flag (a bad or taken --http
// address included), 1 DDS setup failure.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <optional>

#include "idl/fastdds/dds_cli.h"
#include "monitor/app/live_http.h"
#include "monitor/node/monitor_node.h"

namespace {

using namespace scantwin;

struct Config {
  cli::DdsFlags dds;
  monitor::MonitorOptions node;
  std::string http;  // --http [ADDR:]PORT (empty: no page)
  bool http_allow_remote = false;
};

// The monitor node on Fast DDS, with the live page's server when asked for. The server binds
// before the participant is created: a taken port is one line and exit 2 before any DDS traffic.
class MonitorApp final : public net::Application {
 public:
  MonitorApp(const net::FastDdsBusOptions& bo, const monitor::MonitorOptions& o,
             const std::optional<monitor::HttpEndpoint>& http) {
    if (http) {
      server_ = std::make_unique<monitor::LiveHttpServer>(view_, *http);
      std::fprintf(stderr, "monitor: live page on %s%s\n", server_->url().c_str(),
                   http->loopback ? "" : " (NOT loopback: anyone who reaches this address sees the run)");
    }
    bus_ = net::make_fastdds_bus(bo);
    node_ = std::make_unique<monitor::MonitorNode>(*bus_, o);
    if (server_) node_->attach_live(&view_);
  }
  int run() override {
    const int rc = node_->run();
    if (server_) {
      // The final state reaches the open pages and those between two connections (at most 6 s).
      server_->drain(std::chrono::seconds(6));
      server_->stop();
    }
    return rc;
  }
  void stop() override { node_->stop(); }

 private:
  monitor::LiveView view_;  // declared first: outlives the server and the node
  std::unique_ptr<monitor::LiveHttpServer> server_;
  std::unique_ptr<net::Bus> bus_;
  std::unique_ptr<monitor::MonitorNode> node_;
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
  app.add_option("--http", c.http,
                 "serve the live page (read-only) on [ADDR:]PORT, e.g. 127.0.0.1:8080 or 8080 (ADDR: a numeric "
                 "loopback address unless --http-allow-remote; PORT 0: any free port, printed)");
  app.add_flag("--http-allow-remote", c.http_allow_remote,
               "allow a non-loopback --http address (the page shows this machine's controller state to anyone "
               "who reaches it; a warning is printed)");
  if (const auto rc = cli::parse(app, argc, argv, "monitor")) return *rc;
  c.node.live_table = !c.dds.quiet;
  std::optional<monitor::HttpEndpoint> http;
  if (!c.http.empty()) {
    if (const int rc = cli::guarded("monitor", [&] {
          http = monitor::parse_http_endpoint(c.http, c.http_allow_remote);
          return 0;
        }))
      return rc;
    if (!http->loopback)
      std::fprintf(stderr, "monitor: warning: --http %s is not a loopback address: the live page (read-only) is "
                           "reachable from other machines\n", c.http.c_str());
  } else if (c.http_allow_remote) {
    std::fprintf(stderr, "monitor: --http-allow-remote without --http (see monitor --help)\n");
    return 2;
  }
  const net::FastDdsBusOptions bo = cli::bus_options(c.dds, "monitor");
  return net::run_application("monitor", [&] {
    c.node.validate();
    return std::make_unique<MonitorApp>(bo, c.node, http);
  });
}
