// Node logic of `designer serve` (issue 4): the designer as a process on the message bus.
// Pure C++ on idl/bus.h (no Fast DDS here).
//
// Subscribes the FRF (TRANSIENT_LOCAL: a late or restarted designer gets the current one),
// the error chunks and the filter sets (to learn the last design id after a restart).
// Assembles complete scans (idl/scan_assembler.h). A complete scan recorded WITHOUT a peak
// filter (design id 0: the data-formats.md errors.csv condition) is designed from, with
// design_peak_filter() and the offline command's defaults, when
//   - nothing was designed yet by this designer, or
//   - its disturbance has changed: the region-pooled RMS of the designed axis differs from the
//     RMS of the scan of the last design by more than redesign_threshold (relative).
// The result is published as a filter set (design id = last seen + 1), its eq. 29 prediction
// per axis included; an infeasible design is reported on the status topic.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "designer/design.h"
#include "designer/options.h"
#include "idl/bus.h"
#include "idl/scan_assembler.h"
#include "idl/status_publisher.h"

namespace scantwin::designer {

struct DesignerNodeOptions {
  std::vector<int> axes = {0};        // axes to design a peak filter for (paper: x only)
  Options design;                     // design settings (defaults: paper section 4.2)
  double redesign_threshold = 0.2;    // relative change of the designed axis' RMS
  int max_designs = 0;                // stop designing after this many (0 = no limit)
  std::string process_name = "designer";
  bool verbose = true;
  void validate() const;
};

struct DesignRecord {
  std::uint32_t design_id = 0;
  std::uint32_t based_on_scan = 0;
  bool published = false;
  std::string summary;  // one line
  double wall_s = 0.0;  // design time
};

class DesignerNode {
 public:
  DesignerNode(net::Bus& bus, DesignerNodeOptions options);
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
  void status(net::StatusEvent event, const std::string& text, std::uint32_t scan_id = 0,
              std::uint32_t design_id = 0, net::ProcessState state = net::ProcessState::running) {
    status_.publish(event, text, scan_id, design_id, state);
  }
  void on_scan(const net::CompletedScan& scan);

  net::Bus& bus_;
  DesignerNodeOptions o_;
  std::unique_ptr<net::Reader<net::FrequencyResponseMsg>> frf_reader_;
  std::unique_ptr<net::Reader<net::ErrorChunkMsg>> errors_;
  std::unique_ptr<net::Reader<net::FilterSetMsg>> filters_in_;
  std::unique_ptr<net::Writer<net::FilterSetMsg>> filters_out_;
  net::StatusPublisher status_;
  net::ScanAssembler assembler_;
  PlantFrf plant_;
  ControllerFrf controller_;
  std::uint32_t frf_id_ = 0;
  bool have_frf_ = false;
  std::uint32_t last_design_id_ = 0;
  std::optional<double> designed_rms_;  // RMS of the designed axis in the last design's scan
  std::vector<DesignRecord> designs_;
  std::atomic<bool> stop_{false};
};

}  // namespace scantwin::designer
