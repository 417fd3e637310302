// What the monitor's live page shows (docs/live-monitor.md), as one JSON document with a version
// that grows with every change: the monitor node publishes it (monitor_node.h attach_live()), an
// edge (monitor/app/live_http.h, the HTTP server) reads it from other threads. No HTTP here: the
// node stays testable on the in-process bus without a server.
//
// live_state_json() builds the document from the node's data; its fields:
//   format "scantwin live v1", units, axes [x y tz z tx ty] with labels and units,
//   t_s (s since the monitor started), final (the run ended: the numbers are those of report.json),
//   scans [{scan_id, design_id, samples, rms[6], regions [{region, samples, rms[6]}]}] (last 400),
//   changes (exactly report.json "changes": before/after RMS per axis, change_pct),
//   filters (report.json "filters"), events (the filter sets' events: accepted, rejected with the
//   reason, applied, reverted, design published / failed), spectrum (the designed axis's error
//   amplitude spectrum of the last scan and of the last unfiltered one), processes (last status per
//   process: state, age of its last sample; DDS liveliness of the status writers), stream counters.
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <string>
#include <utility>

namespace scantwin::monitor {

class LiveView {
 public:
  struct Snapshot {
    std::uint64_t version = 0;  // 0: nothing published yet
    std::string json;           // the document, serialized once per change
    bool final = false;         // the monitor published its last state
  };
  // Node thread: a new state (serialized JSON). final: the last one (the run ended).
  void publish(std::string json, bool final = false);
  Snapshot snapshot() const;
  // Blocks until a version newer than `seen` exists, close() was called or `timeout` passed;
  // returns the current snapshot either way.
  Snapshot wait_newer(std::uint64_t seen, std::chrono::milliseconds timeout) const;
  // Wakes every waiter for good (the server is stopping).
  void close();
  bool closed() const;

 private:
  mutable std::mutex m_;
  mutable std::condition_variable cv_;
  Snapshot s_;
  bool closed_ = false;
};

}  // namespace scantwin::monitor
