// The HTML report of a distributed run: built by `twin run` (and so by every
// scenario of `twin regress`) from the files the monitor wrote into its report folder
// (MonitorNode::write_design_data): the FRF, the last scan without and the first scan with the
// applied filter, and that filter. "After" is the MEASURED scan with the filter, not a prediction.
#pragma once

#include <string>

namespace scantwin::monitor {

struct RunReportResult {
  bool written = false;
  std::string message;  // what was written, or one line saying why not
};

// report_dir: the monitor's folder; design_config: the design.yaml the designer ran with (empty:
// the defaults); out_html: the page to write. Never throws: a missing or malformed input is a message.
RunReportResult write_run_report(const std::string& report_dir, const std::string& design_config,
                                 const std::string& out_html, const std::string& title);

}  // namespace scantwin::monitor
