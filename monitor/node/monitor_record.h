// The monitor's data and its record (issue 19: run data outlives a crash).
//
// MonitorData is everything the monitor's report is made of. While it runs, the monitor appends
// every FRF, filter set, status event and completed scan to OUT/record.jsonl, one JSON object per
// line, each line one write(2) followed by fdatasync, so a crash (even SIGKILL) leaves a valid
// prefix (a torn last line is ignored on reading). A restarted monitor (--resume) reads it back and
// continues the same record; `twin run` rebuilds report.json from it when the monitor could not
// write its report. Scans missing from the record (scan ids skipped: lost while the monitor or the
// twin was down) make the report "complete": false with the reasons in "incomplete".
//
// Record lines ("type"): start {pid, epoch_s, resumed}, frf {frf_id, source}, filter (as in
// report.json "filters"), event (as in report.json "events"), scan (as in report.json "scans",
// plus "stream": the assembler's counters of this monitor life so far).
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "idl/messages.h"
#include "idl/scan_assembler.h"

namespace scantwin::monitor {

struct RmsRow {
  std::uint32_t region = 0;  // 0 = whole scan
  std::uint64_t samples = 0;
  std::array<double, kNumAxes> rms{};
};

struct ScanStats {
  std::uint32_t scan_id = 0;
  std::uint32_t design_id = 0;
  RmsRow whole;
  std::vector<RmsRow> regions;
  double dominant_x_hz = 0.0;  // only for design 0 scans (0 otherwise)
  double wall_s = 0.0;         // time since the monitor started when the scan completed
};

struct EventRow {
  double wall_s = 0.0;
  net::StatusMsg status;
};

struct Change {
  std::uint32_t from_design = 0, to_design = 0;
  int scans_before = 0, scans_after = 0;
  std::array<double, kNumAxes> before{}, after{};
};

// Everything the report is made of.
struct MonitorData {
  std::string process_name = "monitor";
  std::vector<ScanStats> scans;
  std::map<std::uint32_t, net::FilterSetMsg> filters;
  std::vector<EventRow> events;
  std::vector<std::pair<std::uint32_t, std::string>> frfs;  // (frf_id, source)
  std::optional<net::FrequencyResponseMsg> last_frf;
  std::optional<net::CompletedScan> before_scan;  // last design-0 scan before the first filtered one
  std::optional<net::CompletedScan> after_scan;   // first scan with a filter set active
  // The scan the first applied set (else the first published set) was designed from
  // (based_on_scan), when the monitor recorded it without a filter: what its design is checked on.
  std::optional<net::CompletedScan> designed_scan;
  nlohmann::json stream = nlohmann::json::object();  // assembler counters, summed over monitor lives
  nlohmann::json rejected_samples = nlohmann::json::object();  // per topic, the monitor's readers (this life)
  bool timed_out = false;
  int starts = 1;                   // monitor lives that wrote this record
  std::vector<std::string> notes;   // further reasons the report is incomplete
};

// Pools RMS rows (sample-weighted mean of squares).
RmsRow pool(const std::vector<const RmsRow*>& rows);
// Before/after comparisons, one per design change seen in scan order.
std::vector<Change> changes_of(const std::vector<ScanStats>& scans);
// Scan ids missing between the first and the last recorded scan.
std::vector<std::uint32_t> lost_scans(const std::vector<ScanStats>& scans);

nlohmann::json report_json(const MonitorData& d);
// report.json "changes" (before/after RMS per axis and change_pct), also the live page's (live_view.h).
nlohmann::json changes_json(const std::vector<ScanStats>& scans);
// report.json, rms_scans.csv, rms_before_after.csv, filters.csv, events.csv, rejected.csv and
// write_design_data().
void write_report_files(const MonitorData& d, const std::string& dir);
// See MonitorNode::write_design_data.
std::vector<std::string> write_design_data(const MonitorData& d, const std::string& dir);

// JSON of the record lines (and of report.json's entries).
nlohmann::json scan_json(const ScanStats& s);
nlohmann::json filter_json(const net::FilterSetMsg& f);
// One axis' cascade as filter.json's "cascade" entry (docs/data-formats.md): the peaks, then the
// compensator as {"kind": "lead", "w_z_rad_s", "w_p_rad_s"}.
nlohmann::json cascade_json(const net::AxisFiltersMsg& axis);
nlohmann::json event_json(const EventRow& e);
// Received samples each process dropped, per topic: {"monitor": its own readers' counts,
// "<process>": {"<topic>": count}} from the other processes' samples_rejected events ("warning: N
// received samples rejected; last: scantwin/<topic>: ..."; a count is per reader, the largest seen).
nlohmann::json rejected_samples_by_process(const MonitorData& d);
// The same from the monitor's own counts (MonitorData::rejected_samples) and the events.
nlohmann::json rejected_samples_by_process(const nlohmann::json& own, const std::vector<EventRow>& events);

// Appends lines to a record file (see above). Throws std::runtime_error when it cannot write.
class RecordWriter {
 public:
  RecordWriter() = default;
  RecordWriter(const std::string& path, bool truncate);
  ~RecordWriter();
  RecordWriter(const RecordWriter&) = delete;
  RecordWriter& operator=(const RecordWriter&) = delete;
  RecordWriter(RecordWriter&& o) noexcept : fd_(o.fd_), path_(std::move(o.path_)) { o.fd_ = -1; }
  RecordWriter& operator=(RecordWriter&& o) noexcept;
  bool is_open() const { return fd_ >= 0; }
  void append(const nlohmann::json& line);
  const std::string& path() const { return path_; }

 private:
  int fd_ = -1;
  std::string path_;
};

// The record as data: every complete line; a torn or malformed last line is skipped (counted in
// `skipped_lines`); a malformed line before the last throws std::invalid_argument "FILE:LINE: ...".
// before_scan/after_scan/designed_scan come from DIR/errors_before.csv / errors_after.csv /
// errors_designed.csv when present.
struct RecordContents {
  MonitorData data;
  double first_epoch_s = 0.0;  // system clock at the first start, s
  double last_t_s = 0.0;       // of the last line
  int skipped_lines = 0;
};
RecordContents read_record(const std::string& dir);

// report.json (and the CSV files) from DIR/record.jsonl, with `why` among "incomplete"; false when
// there is no record. Throws on a malformed record.
bool rebuild_report_from_record(const std::string& dir, const std::string& why);

}  // namespace scantwin::monitor
