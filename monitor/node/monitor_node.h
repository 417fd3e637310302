// Node logic of `monitor`: watches every topic, accounts the RMS tracking error per
// axis, per region and per scan, before and after each filter change, prints a live table and
// writes a report folder (JSON + CSV). Pure C++ on idl/bus.h.
//
// RMS: sqrt(mean of e^2) over the samples (mean not removed), in count; "whole scan" pools all
// regions' samples; before/after a change pools all scans recorded with the old / new design.
// Dominant x error frequency (unfiltered scans): maximum of the Hann-windowed DTFT amplitude
// of x (block-averaged to a rate >= 400 Hz first), averaged over the regions, on a log grid
// of 1..100 Hz (800 points, 0.6 % apart).
#pragma once

#include <array>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "idl/bus.h"
#include "idl/scan_assembler.h"
#include "idl/status_publisher.h"
#include "monitor/node/live_view.h"
#include "monitor/node/monitor_record.h"

namespace scantwin::monitor {

struct MonitorOptions {
  int scans = 0;              // done after this many complete scans (0: run until stopped)
  int scans_with_filter = 0;  // ... and at least this many of them with a filter set active
  double timeout_s = 0.0;     // give up after this (0: never); report still written
  std::string out_dir;        // report folder (empty: no report)
  bool live_table = true;     // one line per scan on stdout
  bool publish_rms = true;    // RmsReport on scantwin/rms
  // Continue the record in out_dir/record.jsonl (a restarted monitor, monitor_record.h) instead
  // of starting a new one; without a record there, a new one is started.
  bool resume = false;
  std::string process_name = "monitor";
  void validate() const;
};

class MonitorNode {
 public:
  MonitorNode(net::Bus& bus, MonitorOptions options);
  // Runs until done (0), timeout (3) or stop() (0); writes the report if out_dir is set.
  int run();
  void stop();
  bool step(std::chrono::milliseconds wait);  // one pass; false once done or stopped
  bool done() const;

  const std::vector<ScanStats>& scans() const { return d_.scans; }
  const std::map<std::uint32_t, net::FilterSetMsg>& filters() const { return d_.filters; }
  const std::vector<EventRow>& events() const { return d_.events; }
  const net::ScanAssembler& assembler() const { return assembler_; }
  // Before/after comparisons, one per design change seen in scan order.
  std::vector<Change> changes() const { return changes_of(d_.scans); }
  // Monitor lives that wrote this record (1 + restarts with --resume).
  int starts() const { return d_.starts; }

  nlohmann::json report() const;
  // The live page's state (live_view.h): the node publishes it to `view` after every pass that
  // changed something and at least once a second (ages of the processes), and a last time, final,
  // when run() ends (after the report is written). view outlives the node; nullptr detaches.
  void attach_live(LiveView* view) { live_ = view; }
  nlohmann::json live_state(bool final = false) const;
  // report.json, rms_scans.csv, rms_before_after.csv, filters.csv, events.csv, rejected.csv, and the
  // data of the first filter change in the data-formats.md files (write_design_data).
  void write_report(const std::string& dir) const;
  // The data an engineer needs to re-run or re-plot the first design offline, as received over DDS:
  //   plant.csv, controller.csv   the last FRF received (P 6x6, C diagonal)
  //   errors_before.csv           the last complete scan without a filter before the first change
  //   errors_after.csv            the first complete scan with the first applied filter set
  //   errors_designed.csv         the scan that set was designed from (its based_on_scan), when it
  //                               ran without a filter and the monitor saw it
  //   filter.json                 that filter set's designed axis (data-formats.md filter.json), or,
  //                               with no filter set, feasible=false and the designer's reason
  // Files whose data never arrived are not written. Returns the names written.
  std::vector<std::string> write_design_data(const std::string& dir) const;

 private:
  void on_scan(const net::CompletedScan& scan);
  void status(net::StatusEvent event, const std::string& text, net::ProcessState state = net::ProcessState::running) {
    status_.publish(event, text, 0, 0, state);
  }

  net::Bus& bus_;
  MonitorOptions o_;
  std::unique_ptr<net::Reader<net::ErrorChunkMsg>> errors_;
  std::unique_ptr<net::Reader<net::FrequencyResponseMsg>> frf_;
  std::unique_ptr<net::Reader<net::FilterSetMsg>> filters_in_;
  std::unique_ptr<net::Reader<net::StatusMsg>> status_in_;
  std::unique_ptr<net::Writer<net::RmsReportMsg>> rms_out_;
  net::StatusPublisher status_;
  net::ScanAssembler assembler_;
  void open_record();                  // out_dir/record.jsonl: new, or continued (resume)
  MonitorData with_stream() const;     // d_ with this life's stream counters added
  nlohmann::json own_rejected_samples() const;  // this life's readers' rejected-sample counts per topic
  nlohmann::json stream_now() const;   // this life's assembler counters
  nlohmann::json stream_total() const; // ... plus those of earlier lives
  void record(const nlohmann::json& line);
  MonitorData d_;
  nlohmann::json stream_before_ = nlohmann::json::object();  // counters of earlier lives (resume)
  RecordWriter record_;
  bool design_data_dirty_ = false;
  void update_designed_scan();         // d_.designed_scan from recent_unfiltered_
  void write_design_data_if_due();     // the files of write_design_data when their data changed
  std::vector<net::CompletedScan> recent_unfiltered_;  // the last few design-0 scans before the first filtered one     // write_design_data due (new FRF, before/after scan)
  std::chrono::steady_clock::time_point t0_;
  // When done() first found the scans complete while an expected FRF was still missing.
  mutable std::optional<std::chrono::steady_clock::time_point> scans_done_at_;
  std::atomic<bool> stop_{false};
  bool header_printed_ = false;
  // The live page (attach_live): last status sample per process, the designed axis's spectra.
  struct ProcessSeen {
    net::StatusMsg last;          // the last sample, heartbeats included
    std::string last_event_text;  // the last non-heartbeat sample's text
    double wall_s = 0.0;          // when it arrived, s since start
  };
  struct Spectrum {
    std::uint32_t scan_id = 0, design_id = 0;
    int axis = 0;
    std::vector<double> amplitude;  // count, at live_frequencies_hz()
  };
  void publish_live(bool changed, bool final = false);
  void update_spectra(const net::CompletedScan& scan);
  int designed_axis() const;  // the axis the latest filter set filters (x before any set)
  LiveView* live_ = nullptr;
  std::map<std::string, ProcessSeen> processes_;
  std::optional<Spectrum> spectrum_last_, spectrum_unfiltered_;
  std::chrono::steady_clock::time_point live_published_at_{};
};

// Hann-windowed DTFT amplitude (sine amplitude, count) of one axis of a scan record, averaged over
// its regions, at `f_hz` (block-averaged to a rate >= 4 max(f_hz) first): what dominant_frequency_hz
// maximizes and what the live page plots.
std::vector<double> amplitude_spectrum(const ScanRecord& record, int axis, const std::vector<double>& f_hz);
// The live page's frequency grid: 200 points log-spaced over 1..100 Hz.
const std::vector<double>& live_frequencies_hz();

// Dominant frequency (Hz) of one axis of a scan record, see the header comment.
double dominant_frequency_hz(const ScanRecord& record, int axis, double f_lo_hz = 1.0, double f_hi_hz = 100.0,
                             int points = 800);

}  // namespace scantwin::monitor
