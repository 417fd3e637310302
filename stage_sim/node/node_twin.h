// Node logic of `stage_sim serve`: the twin as a process on the message bus.
// Pure C++ on idl/bus.h (no Fast DDS here): tested with the in-memory bus, run with Fast DDS.
//
//   1. identification experiment (twin/identification.h) -> publish the measured FRF
//      (P 6x6 with coherence, the realized C) on scantwin/frf (TRANSIENT_LOCAL);
//   2. scan after scan (twin/closed_loop.h): simulate, publish the error chunks of every region
//      (paced to real time x speed, or as fast as possible), each saying which design was active;
//   3. every received filter set is checked at once on the twin's own FRF
//      (stage_sim/node_filter_check.h): rejected -> reason on scantwin/status, never applied;
//      accepted -> applied at the start of the next scan, the whole cascade of every axis (peak
//      filters and lead/lag) at once. Each scan starts from rest with the filter states at zero, so
//      the change is bumpless.
//   4. probation (issue 19): the first scan(s) with a newly applied set are compared with the scan
//      before it (Scenario::operation.probation); a set that raised the RMS of any axis beyond the
//      bound, or whose control effort exceeded its bound, is reverted to the set before
//      (filter_reverted on scantwin/status, saying why) and never applied again, nor any set with
//      the same filters.
//   5. with a state file (stage_sim serve --state, set by `twin run`), the active set, the set before
//      it, the reverted sets and the scan counter are kept there (rewritten atomically between
//      scans); a restarted twin resumes from it: it checks the active set again on its own FRF,
//      applies it from its first scan and continues the scan numbering after the scan that was
//      interrupted (that scan is lost: its id never completes).
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "idl/bus.h"
#include "idl/status_publisher.h"
#include "stage_sim/node/node_filter_check.h"
#include "twin/closed_loop.h"
#include "twin/scenario.h"

namespace scantwin::stage_sim {

struct TwinNodeOptions {
  double speed = 0.0;  // simulated s per wall s; 0 = as fast as possible
  int scans = 0;       // scans to run; 0 = until stopped
  // false: scan n uses seed + n - 1 (a new disturbance realization every scan, as on the
  // machine); true: every scan uses the scenario's seed (repeatable: before/after differ only
  // by the filter).
  bool repeat_disturbance = false;
  std::size_t chunk_samples = 1000;  // samples per error chunk (<= 1024)
  std::uint64_t ack_window = 64;     // chunks between acknowledgment waits (flow control)
  double ack_timeout_s = 3.0;        // a reader that does not acknowledge by then is left behind
  int wait_for_readers = 0;          // before scan 1, wait (<= 60 s) for this many error readers
  // ... among them one from a participant of each of these names (e.g. designer, monitor): an
  // observer that matched first does not stand in for the monitor (readiness by role)
  std::vector<std::string> wait_for_roles;
  FilterSafetyOptions safety;        // stage_sim serve takes the margins from the scenario's
                                     // operation.safety
  std::string state_file;            // empty: nothing persisted, nothing resumed
  std::string process_name = "stage_sim";
  bool verbose = true;               // one line per scan / filter event on stderr
  void validate() const;
};

struct TwinScanSummary {
  std::uint32_t scan_id = 0;
  std::uint32_t design_id = 0;
  Vec6 rms_count = Vec6::Zero();
  double simulated_s = 0.0, wall_s = 0.0;
  std::size_t chunks = 0;
};

class TwinNode {
 public:
  TwinNode(net::Bus& bus, twin::Scenario scenario, TwinNodeOptions options);
  ~TwinNode();

  // Runs identification then scans until options.scans are done or stop() (returns 0), or
  // throws on a bus failure.
  int run();
  void stop() {
    stop_.store(true);
    bus_.wake();
  }

  // State, for tests and the serve command (safe to call after run() returned).
  const std::vector<TwinScanSummary>& scans() const { return scans_; }
  std::uint32_t active_design_id() const { return active_id_; }
  std::uint64_t chunks_published() const { return next_sequence_; }
  std::uint64_t rejected_sets() const { return rejected_; }
  std::uint64_t accepted_sets() const { return accepted_; }
  std::uint64_t reverted_sets() const { return reverted_.size(); }
  // Wall time from the end of a scan's publication to the filter set it carried being
  // applied (start of the next scan), per applied set, s.
  const std::vector<double>& apply_latencies_s() const { return apply_latencies_s_; }

  // Optional: provide the FRF instead of running the identification experiment (tests).
  void set_frf(PlantFrf plant, ControllerFrf controller, bool measured);

 private:
  void status(net::StatusEvent event, const std::string& text, std::uint32_t scan_id = 0,
              std::uint32_t design_id = 0, net::ProcessState state = net::ProcessState::running) {
    status_.publish(event, text, scan_id, design_id, state);
  }
  void heartbeat_if_due() { status_.heartbeat_if_due("scanning", active_id_); }
  void poll_filter_sets();  // check every received set at once
  bool stopping() const { return stop_.load(); }
  // The parts of run(), in its order.
  void identify();                // the identification experiment, when no FRF was given
  void wait_for_error_readers();  // up to 60 s for o_.wait_for_readers readers and o_.wait_for_roles
  bool error_readers_ready() const;
  void apply_pending_set(std::uint32_t scan_id);
  void activate(const net::FilterSetMsg& set);  // active_set_, active_id_, active_filters_
  twin::Scenario scenario_for_scan(std::uint32_t scan_id);  // its seed and scan velocity
  void publish_chunks(const twin::ScanResult& res, const std::vector<net::ErrorChunkMsg>& chunks);
  void finish_scan(std::uint32_t scan_id, const twin::ScanResult& res, std::size_t chunks);
  // Probation of the active set after scan `scan_id` (res: that scan); reverts when it failed.
  void judge_probation(std::uint32_t scan_id, const twin::ScanResult& res);
  // A received set with the filters of a reverted one: its id, else 0.
  std::uint32_t same_as_reverted(const net::FilterSetMsg& f) const;
  void save_state() const;         // o_.state_file, atomically
  std::uint32_t resume_state();    // from o_.state_file; returns the first scan id to run

  net::Bus& bus_;
  twin::Scenario scenario_;
  TwinNodeOptions o_;
  std::unique_ptr<net::Writer<net::ErrorChunkMsg>> errors_;
  std::unique_ptr<net::Writer<net::FrequencyResponseMsg>> frf_writer_;
  net::StatusPublisher status_;
  std::unique_ptr<net::Reader<net::FilterSetMsg>> filters_;

  PlantFrf plant_;
  ControllerFrf controller_;
  bool have_frf_ = false, frf_measured_ = true;
  std::atomic<bool> stop_{false};
  std::uint64_t next_sequence_ = 0;
  std::uint32_t active_id_ = 0;
  double velocity_m_s_ = 0.0;  // of the last scan (0: none yet)
  std::vector<twin::PeakFilterSetting> active_filters_;
  std::vector<twin::LeadLagSetting> active_compensators_;  // the active set's lead/lags (issue 20)
  net::FilterSetMsg active_set_;     // design_id 0: no filter
  net::FilterSetMsg previous_set_;   // the set before the active one (what a revert goes back to)
  int probation_left_ = 0;           // scans of the active set still to be judged
  Vec6 probation_reference_ = Vec6::Zero();  // RMS of the scan before the set, count
  std::map<std::uint32_t, net::FilterSetMsg> reverted_;  // by design id
  std::uint32_t scan_started_ = 0, scan_done_ = 0;
  bool have_pending_ = false;
  net::FilterSetMsg pending_;
  std::map<std::uint32_t, std::chrono::steady_clock::time_point> scan_end_;  // per published scan
  twin::ScanBuffers scan_buffers_;  // the full-rate records, reused scan after scan (twin/closed_loop.h)
  bool warned_ack_ = false;  // the acknowledgment timeout was reported once
  std::uint64_t rejected_ = 0, accepted_ = 0;
  std::vector<TwinScanSummary> scans_;
  std::vector<double> apply_latencies_s_;
};

}  // namespace scantwin::stage_sim
