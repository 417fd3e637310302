// Node logic of `designer serve` (issue 4): the designer as a process on the message bus.
// Pure C++ on idl/bus.h (no Fast DDS here).
//
// Subscribes the FRF (TRANSIENT_LOCAL: a late or restarted designer gets the current one),
// the error chunks, the filter sets (the current one, also to continue the design-id numbering
// after a restart) and design requests. Assembles complete scans (idl/scan_assembler.h).
//
// The design condition of data-formats.md is a scan WITHOUT peak filters. On each complete scan
// the designer designs
//   - from a scan without a filter: when nothing was designed yet, or the disturbance changed
//     since the scan of the last design: the pooled RMS of the first designed axis differs by more
//     than redesign_threshold (relative), or its spectral peak (designer/peak.h, the design's own
//     omega search) moved by more than redesign_peak_shift (relative) AND the amplitude at the old
//     peak fell below half its reference (the line moved; two comparable peaks trading places
//     from scan to scan do not count);
//   - from a scan with one of its filter sets running, when the filter no longer matches the
//     disturbance (e.g. a scan-velocity change moved the cogging line): the measured RMS of the
//     first designed axis exceeds that set's eq. 29 prediction by more than redesign_threshold,
//     or a line appeared: at some frequency of the detection grid (peak_band_hz, else the FRF
//     points up to 100 Hz) the measured region-averaged amplitude is more than
//     redesign_line_factor x the eq. 29 predicted one (its maximum within +-5 % in frequency),
//     at least half the largest measured amplitude, and a sine of that amplitude carries at least
//     25 % of the measured RMS (so neither a residual deep in the filter's notch nor the
//     point-to-point scatter of a random spectrum counts). Lower-than-predicted
//     errors are no reason to redesign. Such a scan is first mapped back to the design condition with the general eq. 29,
//       e_0 = (I + P C)^-1 (I + P C F_running) e      (Eq29Predictor::transform, capped gain:
//     inside the running filter's own band e_0 stays the measured error, see prediction.h).
//     A set it did not design (a restarted designer sees its predecessor's) is adopted: its first
//     scan's RMS becomes the expected one, nothing is designed;
//   - on request (topic scantwin/design_requests): at once from the last complete scan it holds,
//     or from the next one; the request may name the axis and the filter frequency.
// After publishing a set it waits for the twin to run it: scans made with older sets are not
// judged (if the twin rejects the set, the designer stays quiet until a request).
// The result is published as a filter set that REPLACES the running one (one filter per designed
// axis, design id = last seen + 1), its eq. 29 prediction per axis included; an infeasible design
// is reported on the status topic (design_failed) and the running filter stays. Status texts of a
// requested design contain "request N from 'REQUESTER'".
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "designer/core/design.h"
#include "designer/core/options.h"
#include "idl/bus.h"
#include "idl/scan_assembler.h"
#include "idl/status_publisher.h"

namespace scantwin::designer {

class Eq29Predictor;  // designer/prediction.h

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
  std::string process_name = "designer";
  bool verbose = true;
  void validate() const;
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
  void stop();
  // One pass of the loop (take everything, maybe design); false once stopped. For tests.
  bool step(std::chrono::milliseconds wait);

  const std::vector<DesignRecord>& designs() const { return designs_; }
  bool have_frf() const { return have_frf_; }
  std::uint32_t last_design_id() const { return last_design_id_; }
  const net::ScanAssembler& assembler() const { return assembler_; }

 private:
  // The scan's errors without peak filters (eq. 29 inverse), or nullopt (status said why).
  std::optional<ScanRecord> unfiltered_equivalent(const net::CompletedScan& scan);
  struct Reference {
    double rms = 0.0;          // pooled RMS of e_0 on the first designed axis, count
    double peak_hz = 0.0;      // its spectral peak
    std::size_t peak_index = 0;
    std::vector<double> amp;   // region-averaged amplitude on the FRF points, count
  };
  Reference reference_of(const ScanRecord& record) const;
  void status(net::StatusEvent event, const std::string& text, std::uint32_t scan_id = 0,
              std::uint32_t design_id = 0, net::ProcessState state = net::ProcessState::running) {
    status_.publish(event, text, scan_id, design_id, state);
  }
  void on_scan(const net::CompletedScan& scan);
  void on_request(const net::DesignRequestMsg& request);
  void design_from(const net::CompletedScan& scan, const ScanRecord& unfiltered, const std::string& reason,
                   const net::DesignRequestMsg* request);

  net::Bus& bus_;
  DesignerNodeOptions o_;
  std::unique_ptr<net::Reader<net::FrequencyResponseMsg>> frf_reader_;
  std::unique_ptr<net::Reader<net::ErrorChunkMsg>> errors_;
  std::unique_ptr<net::Reader<net::FilterSetMsg>> filters_in_;
  std::unique_ptr<net::Reader<net::DesignRequestMsg>> requests_;
  std::unique_ptr<net::Writer<net::FilterSetMsg>> filters_out_;
  net::StatusPublisher status_;
  net::ScanAssembler assembler_;
  PlantFrf plant_;
  ControllerFrf controller_;
  std::unique_ptr<Eq29Predictor> eq29_;  // on plant_/controller_, FFTW plans kept across scans
  std::uint32_t frf_id_ = 0;
  bool have_frf_ = false;
  std::uint32_t last_design_id_ = 0;
  std::map<std::uint32_t, net::FilterSetMsg> sets_;  // every filter set seen (ours, predecessors', others')
  std::optional<Reference> reference_;               // of the unfiltered scan of the last design
  struct Expected {
    double rms = 0.0;          // eq. 29 RMS of the first designed axis with the set (or adopted), count
    std::vector<double> amp;   // region-averaged amplitude on detect_hz_, count
  };
  std::vector<double> detect_hz_;                    // line-detection grid (subset of the FRF points)
  std::vector<double> axis_amplitude(const ScanRecord& record) const;  // first designed axis on detect_hz_
  std::map<std::uint32_t, Expected> expected_;       // per running set
  std::optional<std::uint32_t> last_published_;      // our newest set
  std::optional<net::CompletedScan> last_scan_;      // for requests
  std::vector<net::DesignRequestMsg> pending_requests_;
  int automatic_designs_ = 0;
  std::vector<DesignRecord> designs_;
  std::atomic<bool> stop_{false};
};

}  // namespace scantwin::designer
