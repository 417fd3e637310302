// The designer as a process on the message bus (`designer serve`), on idl/bus.h only: it assembles
// complete scans, decides when to design again (docs/designer-node.md), designs and publishes the
// filter set that replaces the running one. With a cascade in the design config (design.yaml
// `filters`, `tune_omega`, `compensator`; issue 20) it grows and shrinks the running cascade instead:
// a new line gets a filter designed with the running ones in the loop, a filter whose line is gone
// is removed, and the whole cascade is designed again only when that does better by a margin.
// A running set that is not its own (another designer's, a predecessor's) is adopted or superseded.
#pragma once

#include <array>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "designer/core/design.h"
#include "designer/core/options.h"
#include "idl/bus.h"
#include "idl/scan_assembler.h"
#include "idl/status_publisher.h"

namespace scantwin::designer {

class Eq29Predictor;  // designer/core/prediction.h

// "request N from 'REQUESTER'": how the designer's status texts name a request (what
// `designer request` waits for).
std::string design_request_tag(const net::DesignRequestMsg& request);

struct DesignerNodeOptions {
  std::vector<int> axes = {0};        // axes to design a peak filter for (paper: x only)
  Options design;                     // design settings (defaults: paper section 4.2)
  double redesign_threshold = 0.2;    // relative change of the designed axis' (unfiltered-equivalent) RMS
  double redesign_peak_shift = 0.03;  // relative move of its spectral peak frequency
  double redesign_line_factor = 3.0;  // measured / predicted amplitude of a line under a running set
  int max_designs = 0;                // automatic designs before going idle (0 = no limit; requests always)
  // Cascade mode (design.cascade.enabled()) only:
  double cascade_redesign_margin = 0.10;  // a whole redesign replaces an axis' grown cascade if its eq. 29
                                          // RMS of that axis is lower by this (relative)
  double cascade_gone_fraction = 0.03;    // a running peak filter whose removal raises its axis' eq. 29
                                          // RMS by less (relative) has lost its line: it is removed

  std::string process_name = "designer";
  bool verbose = true;
  void validate() const;
  // Takes design.running (design.yaml's axes, cascade_gone_fraction, cascade_redesign_margin) where
  // set; its axes only when no --axis flag was given (axes_from_flag).
  void take_running_settings(bool axes_from_flag);
};

struct DesignRecord {
  std::uint32_t design_id = 0;      // 0: nothing published (infeasible or rejected input)
  std::uint32_t based_on_scan = 0;
  std::uint32_t request_id = 0;     // 0: automatic
  bool published = false;
  std::string reason;               // why it was designed (first scan, RMS change, peak move, request)
  std::string summary;              // one line
  double wall_s = 0.0;              // design time
};

class DesignerNode {
 public:
  DesignerNode(net::Bus& bus, DesignerNodeOptions options);
  ~DesignerNode();
  // Runs until stop(); returns 0.
  int run();
  void stop() {
    stop_.store(true);
    bus_.wake();
  }
  // One pass of the loop (take everything, maybe design); false once stopped. For tests.
  bool step(std::chrono::milliseconds wait);

  const std::vector<DesignRecord>& designs() const { return designs_; }
  bool have_frf() const { return have_frf_; }
  std::uint32_t last_design_id() const { return last_design_id_; }
  const std::map<std::uint32_t, net::FilterSetMsg>& reverted() const { return reverted_; }
  const net::ScanAssembler& assembler() const { return assembler_; }

 private:
  // The scan's errors without peak filters (eq. 29 inverse), or nullopt (status said why).
  std::optional<ScanRecord> unfiltered_equivalent(const net::CompletedScan& scan);
  struct AxisReference {
    double rms = 0.0;          // pooled RMS of e_0 on the axis, count
    double peak_hz = 0.0;      // its spectral peak
    std::size_t peak_index = 0;
    std::vector<double> amp;   // region-averaged amplitude on the FRF points, count
  };
  using Reference = std::array<AxisReference, kNumAxes>;  // every designed axis (the others empty)
  Reference reference_of(const ScanRecord& record) const;
  void status(net::StatusEvent event, const std::string& text, std::uint32_t scan_id = 0,
              std::uint32_t design_id = 0, net::ProcessState state = net::ProcessState::running) {
    status_.publish(event, text, scan_id, design_id, state);
  }
  // The id of the next set it publishes: one past the highest id seen on scantwin/filters
  // (ours, a predecessor's or another's); after 4294967295 the numbering restarts at 1, as 0
  // means 'no filter' and the twin refuses it. Ids already seen are skipped, so the next set
  // never repeats the twin's running or pending set (which the twin would ignore).
  std::uint32_t next_design_id() const;
  void on_scan(const net::CompletedScan& scan);
  void on_request(const net::DesignRequestMsg& request);
  void design_from(const net::CompletedScan& scan, const ScanRecord& unfiltered, const std::string& reason,
                   const net::DesignRequestMsg* request);
  // A designed set before it is published.
  struct Candidate {
    net::FilterSetMsg set;
    bool ok = true;
    std::string summary;
    std::chrono::steady_clock::time_point t0;
  };
  // filters[axis] > 0: that many peaks on the axis instead of the design.yaml's (a grown cascade's redesign).
  Candidate design_set(const net::CompletedScan& scan, const ScanRecord& unfiltered,
                       const net::DesignRequestMsg* request, const std::array<int, kNumAxes>& filters = {});
  void publish(const net::CompletedScan& scan, const ScanRecord& unfiltered, const std::string& reason,
               const net::DesignRequestMsg* request, Candidate c);
  bool cascade_mode() const { return o_.design.cascade.enabled(); }
  // Eq. 29 errors with `set` running, from the unfiltered errors (the paper's single filter as before).
  ScanRecord predicted_errors(const ScanRecord& unfiltered, const net::FilterSetMsg& set);
  // Their pooled RMS per axis.
  Vec6 predicted_rms(const ScanRecord& unfiltered, const net::FilterSetMsg& set);
  // Cascade mode, a scan with our set running: on every designed axis remove filters whose line is
  // gone, add one for a new line (lines: axis -> Hz), or design the axis' whole cascade again;
  // publishes what wins (or says it keeps the set).
  void update_cascade(const net::CompletedScan& scan, const ScanRecord& unfiltered, const std::string& reason,
                      const std::map<int, double>& lines);
  // Cascade mode: the running peak filters of `axis` whose line is gone (indices); expected_amp: the
  // axis' eq. 29 expected amplitude on detect_hz_ with the set (nullptr: none).
  std::vector<std::size_t> gone_filters(const ScanRecord& unfiltered, const net::FilterSetMsg& running, int axis,
                                        const std::vector<double>& measured_amp,
                                        const std::vector<double>* expected_amp, std::string& why);
  // Max of the measured and of the expected amplitude within +-5 % of f_hz on detect_hz_ ({0, 0}: none).
  std::pair<double, double> local_amplitudes(double f_hz, const std::vector<double>& measured,
                                             const std::vector<double>* expected) const;
  // A new line on one axis under a running set: the detection grid index where the measured amplitude
  // stands highest above the eq. 29 expected envelope (docs/designer-node.md), if any.
  struct Line {
    std::size_t index = 0;
    double hz = 0.0, amp = 0.0, ratio = 0.0;
  };
  std::optional<Line> new_line(const std::vector<double>& amp, double measured_rms,
                               const std::vector<double>& expected_amp) const;
  // The controller FRF with every axis' running cascade in it (C_l F_l): the running loop.
  ControllerFrf loop_controller(const net::FilterSetMsg& running) const;
  // One peak for a new line at line_hz on `axis` designed on the running loop (the set `kept`: the running
  // one less its gone peaks, the axis' peaks narrowed if that makes room) from the measured errors of `scan`
  // (ran with `running`) mapped to that loop; nullopt if none (why: last_in_loop_failure_).
  struct InLoopGrowth {
    net::FilterSetMsg base;  // the loop the peak was designed on
    ScanRecord errors;       // its design condition
    Cascade sections;        // the axis' whole cascade with the new peak
    std::string note;
  };
  std::optional<InLoopGrowth> grow_in_loop(const net::CompletedScan& scan, const net::FilterSetMsg& running,
                                           const net::FilterSetMsg& kept, const DesignGrid& grid, int axis,
                                           double line_hz);
  std::string last_in_loop_failure_;
  // Our newest set (not `running_id`) that the twin ran and did not revert, with peaks of `axis` on the
  // lines of `set`'s (each within 5 %), if any.
  std::optional<std::uint32_t> earlier_set_with_peaks_of(const net::FilterSetMsg& set, std::uint32_t running_id,
                                                         int axis) const;
  std::set<std::uint32_t> ran_;  // sets the twin ran a scan with
  // A running set that is not ours: adopt it (watch it) or supersede it (publish ours).
  void adopt_or_supersede(const net::CompletedScan& scan);
  void on_twin_status(const net::StatusMsg& s);  // filter_applied / filter_rejected of the twin

  net::Bus& bus_;
  DesignerNodeOptions o_;
  net::StatusPublisher status_;
  net::ScanAssembler assembler_;  // complete scans from errors_
  // Its topics (ARCHITECTURE.md): FRF, error chunks and filter sets in, requests in, filter sets out.
  std::unique_ptr<net::Reader<net::FrequencyResponseMsg>> frf_reader_;
  std::unique_ptr<net::Reader<net::ErrorChunkMsg>> errors_;
  std::unique_ptr<net::Reader<net::FilterSetMsg>> filters_in_;
  std::unique_ptr<net::Reader<net::DesignRequestMsg>> requests_;
  std::unique_ptr<net::Reader<net::StatusMsg>> status_in_;  // the twin's filter_reverted events
  std::unique_ptr<net::Writer<net::FilterSetMsg>> filters_out_;
  PlantFrf plant_;
  ControllerFrf controller_;
  std::unique_ptr<Eq29Predictor> eq29_;  // on plant_/controller_, FFTW plans kept across scans
  std::uint32_t frf_id_ = 0;
  bool have_frf_ = false;
  std::uint32_t last_design_id_ = 0;
  std::map<std::uint32_t, net::FilterSetMsg> sets_;  // every filter set seen (ours, predecessors', others')
  std::optional<Reference> reference_;               // of the unfiltered scan of the last design
  using Amplitudes = std::array<std::vector<double>, kNumAxes>;  // per designed axis on detect_hz_ (others empty)
  struct Expected {
    Vec6 rms = Vec6::Zero();   // eq. 29 RMS per axis with the set (or measured, adopted), count
    Amplitudes amp;            // region-averaged amplitude on detect_hz_ per designed axis, count
  };
  std::vector<double> detect_hz_;                    // line-detection grid (subset of the FRF points)
  Amplitudes amplitudes(const ScanRecord& record) const;
  Expected expected_of(const ScanRecord& record) const { return Expected{pooled_rms_of(record), amplitudes(record)}; }
  static Vec6 pooled_rms_of(const ScanRecord& record);
  std::map<std::uint32_t, Expected> expected_;       // per running set
  std::optional<std::uint32_t> last_published_;      // our newest set (while the twin has not run it)
  std::set<std::uint32_t> ours_;                     // ids this designer published
  bool newest_ran_ = false;                          // a scan with last_published_ arrived
  std::optional<net::CompletedScan> last_scan_;      // for requests
  std::vector<net::DesignRequestMsg> pending_requests_;
  int automatic_designs_ = 0;
  std::vector<DesignRecord> designs_;
  // Sets the twin reverted after probation (by id, with their filters): never published again.
  std::map<std::uint32_t, net::FilterSetMsg> reverted_;
  void on_revert(const net::StatusMsg& s);
  std::uint32_t same_as_reverted(const net::FilterSetMsg& f) const;  // its id, else 0
  std::atomic<bool> stop_{false};
};

}  // namespace scantwin::designer
