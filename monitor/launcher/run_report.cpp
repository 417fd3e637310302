#include "monitor/launcher/run_report.h"

#include <ctime>
#include <filesystem>
#include <optional>

#include "designer/core/design.h"
#include "designer/io/design_yaml.h"
#include "designer/core/options.h"
#include "designer/core/peak.h"
#include "designer/core/spectra.h"
#include "designer/report/report.h"
#include "twin/axes.h"
#include "twin/format.h"
#include "twin/io/data_files.h"

namespace scantwin::monitor {

namespace fs = std::filesystem;

RunReportResult write_run_report(const std::string& report_dir, const std::string& design_config,
                                 const std::string& out_html, const std::string& title) {
  RunReportResult out;
  const fs::path d(report_dir);
  for (const char* need : {"plant.csv", "controller.csv", "errors_before.csv", "filter.json"})
    if (!fs::is_regular_file(d / need)) {
      out.message = "no HTML report: the monitor did not record " + std::string(need) +
                    " (no FRF or no complete scan without a filter arrived)";
      return out;
    }
  try {
    designer::DesignInput in;
    in.plant = io::read_plant_csv((d / "plant.csv").string());
    in.controller = io::read_controller_csv((d / "controller.csv").string(), {&in.plant.freq_hz, "plant.csv"});
    // The design is checked on the scan it was designed from (errors_designed.csv, its
    // based_on_scan), not on the last scan without a filter, which is another realization.
    io::Metadata before_meta, designed_meta;
    const ScanRecord before = io::read_errors_csv((d / "errors_before.csv").string(), &before_meta);
    const bool have_designed = fs::is_regular_file(d / "errors_designed.csv");
    in.errors = have_designed ? io::read_errors_csv((d / "errors_designed.csv").string(), &designed_meta) : before;
    io::FilterResultFile filter = io::read_filter_json((d / "filter.json").string());
    const auto axis = axis_index(filter.axis);
    if (!axis) throw std::invalid_argument((d / "filter.json").string() + ":0: unknown axis '" + filter.axis + "'");
    in.axis = *axis;
    const designer::Options options = design_config.empty() ? designer::Options{} : designer::load_design_yaml(design_config);
    if (!filter.feasible && !(filter.filter.omega_rad_s > 0.0)) {
      // No filter was designed: mark where the designer looks (its own peak search on the scan).
      const designer::PeakEstimate p = designer::find_peak(
          in.plant.freq_hz, designer::average_amplitude(designer::region_spectra_at(in.errors, in.plant.freq_hz)),
          in.axis, options.peak_band_hz);
      filter.filter.omega_rad_s = p.omega_rad_s;
    }
    std::optional<ScanRecord> after;
    if (fs::is_regular_file(d / "errors_after.csv")) after = io::read_errors_csv((d / "errors_after.csv").string());
    report::ReportSources src;
    src.plant = (d / "plant.csv").string() + " (FRF received over DDS)";
    src.controller = (d / "controller.csv").string();
    auto scan_of = [](const io::Metadata& m) {
      for (const auto& [k, v] : m)
        if (k == "scan_id") return "scan " + v;
      return std::string("scan ?");
    };
    src.errors = have_designed
                     ? (d / "errors_designed.csv").string() + " (" + scan_of(designed_meta) +
                           ", the scan the filter was designed from; the last scan without a filter before the change, " +
                           scan_of(before_meta) + ", is " + (d / "errors_before.csv").string() + ")"
                     : (d / "errors_before.csv").string() + " (" + scan_of(before_meta) +
                           ", the last scan without a filter; the scan the filter was designed from was not recorded)";
    src.filter = (d / "filter.json").string() + " (the filter set the twin applied)";
    src.config = design_config.empty() ? "designer defaults" : design_config;
    if (after) src.measured = (d / "errors_after.csv").string() + " (first scan with the filter)";
    report::ReportInput r = report::make_report_input(in, options, filter, src, after ? &*after : nullptr);
    r.title = title;
    r.generated_utc = format_utc(std::time(nullptr), "%Y-%m-%d %H:%M UTC");
    report::write_html_report(r, out_html);
    out.written = true;
    out.message = out_html;
  } catch (const std::exception& e) {
    out.message = std::string("no HTML report: ") + e.what();
  }
  return out;
}

}  // namespace scantwin::monitor
