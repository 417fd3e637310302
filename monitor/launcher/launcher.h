// `twin run SCENARIO`: launches the distributed twin on a private DDS domain.
//
// Starts `monitor` (first: the error stream is VOLATILE), `designer serve` and `stage_sim serve`
// as separate processes (stdout/stderr to RUN/logs/*.log), waits until the monitor has seen the
// scans asked for (N scans, M of them with a designed filter active), stops the processes with
// SIGTERM (SIGKILL after a grace period), then prints the per-axis RMS table before/after the
// filter change and the filter that was designed, checks the expectations and writes
// RUN/summary.txt next to the monitor's report (RUN/report/).
//
// Expectations (defaults): the designed x filter lies within 10 % of the
// dominant x error frequency; x RMS after <= (1 - 0.15) x before; x RMS after within 10 % of the
// designer's eq. 29 prediction; no lost error chunk; every process alive until stopped.
// Supervision (supervise.h): a child that ends early is restarted (bounded, with backoff); every
// child dies with the launcher. A run whose monitor did not write its report gets one rebuilt from
// the monitor's record (monitor/node/monitor_record.h), marked incomplete.
// Exit status: 0 all good, 2 bad flag, 3 the scans did not arrive in time, 4 an expectation
// failed, 5 a process died more often than it may be restarted or failed to start, 6 all good
// but only after restarting a process (summary.txt lists each death and restart, and what the
// record lacks), 1 internal error.
#pragma once

#include <atomic>
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "monitor/launcher/supervise.h"

namespace scantwin::monitor {

struct Expectations {
  bool enabled = true;
  double min_x_improvement = 0.15;     // relative reduction of the x RMS
  double prediction_tolerance = 0.10;  // |after - predicted| / predicted
  double omega_tolerance = 0.10;       // |f_filter - f_dominant| / f_dominant
};

struct LauncherOptions {
  std::string scenario_file;
  int scans = 3;            // complete scans the monitor must see
  int after_filter = 1;     // ... with a filter set active
  double timeout_s = 1800;  // for the monitor
  double grace_s = 60;      // SIGTERM -> SIGKILL
  std::string run_dir;      // default runs/<scenario stem>-<UTC time in ms>[-N], new; a given one must not hold a run
  int domain = -1;          // default: the first free id from 100 + pid % 100 (monitor/launcher/run_isolation.h)
  bool domain_is_locked = false;  // the caller holds the domain's lock already (twin regress)
  // DDS-Security (run_isolation.h): by default a PKI made afresh in RUN/security; security_dir: use
  // that PKI folder instead; insecure: the explicit opt-out.
  std::string security_dir;
  bool insecure = false;
  std::uint64_t run_id = 0;  // 0: a new random one
  std::string speed = "max";
  bool repeat_disturbance = false;
  // Error-stream readers besides the designer and the monitor (an observer such as a Cyclone DDS or
  // test subscriber) that must see scan 1 from its start: the twin waits for 2 + this many readers
  // before scan 1, among them the designer's and the monitor's (by participant name), so an
  // observer never stands in for either.
  int extra_error_readers = 0;
  std::string design_config;  // designer --config
  std::string stage_sim_exe, designer_exe, monitor_exe;
  Expectations expect;
  RestartPolicy restart;      // of a child that ends before the run does (supervise.h)
  // The monitor's live page (monitor --http, docs/live-monitor.md): "ADDR:PORT" as parsed and checked
  // by the caller (twin_main: parse_http_endpoint), passed on to the monitor and to a restarted one;
  // empty: no page. http_allow_remote: --http-allow-remote as well.
  std::string http;
  bool http_allow_remote = false;
  void validate() const;  // throws std::invalid_argument
};

struct ExpectationResult {
  std::string text;
  bool passed = false;
};

// Evaluates the expectations on a monitor report (monitor/node/monitor_node.h report()).
std::vector<ExpectationResult> evaluate_expectations(const nlohmann::json& report, const Expectations& e);
// The before/after table and the designed filter, as printed by `twin run`.
std::string format_summary(const nlohmann::json& report);

// Runs everything; returns the exit status above. `stop` (from a signal) ends the run early.
int run_twin(const LauncherOptions& options, const std::atomic<bool>* stop = nullptr);

}  // namespace scantwin::monitor
