// The `expect:` block of a scenario file (schema: docs/scenarios.md) and its evaluation.
// A bad block -> ExpectError with one line "FILE:LINE: key 'expect.a.b': problem".
#pragma once

#include <array>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "twin/axes.h"

namespace scantwin::monitor {

class ExpectError : public std::invalid_argument {
 public:
  explicit ExpectError(const std::string& one_line) : std::invalid_argument(one_line) {}
};

enum class Injection { none, designer_sigkill, rogue_filter };
const char* to_string(Injection i);

struct RunSettings {
  int scans = 3;
  int after_filter = 1;
  double timeout_s = 240.0;
  std::string speed = "max";
  bool repeat_disturbance = false;
  Injection inject = Injection::none;
};

struct Tolerance {
  double value = 0.0;      // Hz
  double tolerance = 0.0;  // relative
};

struct AxisRmsBounds {
  std::optional<double> max_ratio;  // after / before
  std::optional<double> min_ratio;  // after / before at least this (an axis the filter makes worse)
  std::optional<double> max_after, min_before, max_before;  // count
};

struct RejectedBounds {
  int min = 0;
  std::optional<int> max;
  std::string reason;  // substring of every rejection reason (empty: any)
};

struct ScenarioExpectations {
  RunSettings run;
  std::optional<bool> feasible, filter_applied, margins_held, single_design;
  std::optional<Tolerance> filter_hz, dominant_hz;
  std::optional<double> filter_near_dominant;
  std::optional<std::vector<double>> region_peaks_hz;
  double region_peaks_tolerance = 0.03;
  std::array<AxisRmsBounds, kNumAxes> rms;
  std::optional<double> prediction_tolerance;
  std::optional<std::string> binding;  // "circle" | "gershgorin"
  std::optional<RejectedBounds> rejected;
  std::optional<long long> samples_lost;
  std::optional<int> designer_restarts;
  struct Redesign {
    std::optional<int> min_applied_designs;
    std::optional<Tolerance> last_filter_hz;
    int reference_scan = 0;               // 0: no x_vs_scan check
    double max_ratio_vs_scan = 0.0;
  };
  std::optional<Redesign> redesign;
  // Issue 20: the running designer grows and shrinks a cascade (expect.cascade, docs/scenarios.md).
  struct Phase {
    int from_scan = 1, to_scan = 1;  // scan ids, inclusive
    int line = 0;                    // of the phase in the scenario file (messages)
    // The peak filters (Hz) of the set the phase's last scan ran, per axis (absent: not checked).
    std::array<std::optional<std::vector<double>>, kNumAxes> peaks_hz;
    // RMS (count) pooled over the phase's scans that ran that set.
    std::array<std::optional<double>, kNumAxes> max_rms, min_rms;
  };
  struct Cascade {
    std::vector<Phase> phases;
    double peak_tolerance = 0.05;  // relative
    std::optional<int> added_min, removed_min, redesigned_max;  // the designer's published cascade events
    std::optional<int> max_applied_sets;                        // distinct sets the twin ran scans with
  };
  std::optional<Cascade> cascade;
};

// The parts of a scenario file `twin regress` reads: expectations and the design block as YAML
// text ("" when absent), plus the scenario name.
struct ScenarioSpec {
  std::string file, name;
  ScenarioExpectations expect;
  std::string design_yaml;
  int design_line = 0;                          // line of the design: key (1-based)
  std::vector<std::pair<std::string, int>> design_key_lines;  // each design key and its line
};

// Parses the `expect:` node of the YAML text of a scenario (absent: defaults, nothing checked
// except samples_lost = 0 and that the run completes). Throws ExpectError (one line).
ScenarioSpec parse_scenario_spec(const std::string& yaml_text, const std::string& file);
ScenarioSpec load_scenario_spec(const std::string& path);

// What one run produced, gathered from the monitor's report.json, the processes' logs and the
// regress observer (FRF-based constraint check, per-region peaks). Plain data: unit tests build it.
struct RunFacts {
  int launcher_status = -1;  // run_twin() exit status (0 = scans complete, processes clean)
  std::string launcher_failure;  // its summary's FAILED: line(s), without the prefix (empty: none)
  bool have_report = false;
  int scans = 0;
  std::vector<unsigned> scan_designs;  // design id per completed scan, in order
  std::vector<unsigned> scan_ids;      // ... its scan id
  std::vector<double> scan_rms_x;      // ... its x RMS, count
  std::vector<double> scan_samples;    // ... its samples (pooling weights)
  std::optional<double> last_filter_hz;  // x filter of the last set the twin ran a scan with, Hz
  bool changed = false;                // a change from design 0 to a filter set was seen
  unsigned applied_design = 0;
  std::array<double, kNumAxes> rms_before{}, rms_after{};  // count
  double dominant_x_hz = 0.0;           // x, first unfiltered scan, Hz
  // x, of the unfiltered scan the applied set was designed from (the x error has two near-equal
  // lines, 6.54 and 7.5 Hz in paper_x_axis: which one leads depends on the scan), Hz; 0: not recorded
  double design_scan_dominant_x_hz = 0.0;
  std::vector<double> region_peaks_hz;  // x, per region, first unfiltered scan
  int designs_published = 0, designs_failed = 0;
  std::vector<std::string> design_failures;  // designer's reasons
  std::optional<double> filter_hz;           // x filter of the applied set (else the first published), Hz
  std::optional<double> predicted_x_with;    // eq. 29, count
  int rejected = 0;
  std::vector<std::string> rejections;       // twin's reasons
  long long sequence_gaps = 0, lost_samples = 0;
  // Constraint slack at the applied x filter on the twin's FRF (normalized g, <= 0 holds).
  std::optional<double> circle_worst, gershgorin_worst;
  int designer_restarts = 0;
  int designer_frf_receptions = 0;  // "received FRF" lines of all designer instances
  double wall_s = 0.0;
  // Issue 20 (expect.cascade): every axis' RMS per completed scan (as scan_ids), the peak filters (Hz)
  // of every set in the report per axis, the designer's published cascade events.
  std::vector<std::array<double, kNumAxes>> scan_rms;
  std::map<unsigned, std::array<std::vector<double>, kNumAxes>> set_peaks_hz;
  int cascade_added = 0, cascade_removed = 0, cascade_redesigned = 0;
  // Per phase of expect.cascade, "phase<i>_<axis>_rms" (count), from phase_facts(): golden figures.
  std::vector<std::pair<std::string, double>> phase_figures;
  // With phases, x_after (pooled over every scan of the first set, whichever lines came and went
  // meanwhile, so over a number of scans that depends on timing) is not a golden figure.
  bool x_after_golden = true;
};

// Fills f.phase_figures from the facts and e.cascade (nothing without it).
void phase_facts(const ScenarioExpectations& e, RunFacts& f);

struct CheckResult {
  std::string text;
  bool passed = false;
};

std::vector<CheckResult> evaluate(const ScenarioExpectations& e, const RunFacts& f);
bool all_passed(const std::vector<CheckResult>& checks);

// Golden figures: the key figures of a scenario's run, frozen in
// scenarios/golden/<stem>.json by `twin regress --update-golden` (only for scenarios whose every
// scan has the same disturbance realization, run.repeat_disturbance: their figures repeat from
// run to run) and compared on every later run when the file exists, each with the relative
// tolerance stored next to it:
//   {"scenario": "...", "x_before": {"value": 69.335, "tolerance": 0.02}, "x_after": ...,
//    "filter_hz": {... 0.005}, "predicted_x_with": {... 0.01}}
// A figure the run does not have (no filter change) is left out.
nlohmann::json golden_from_facts(const RunFacts& f, const std::string& scenario);
// One check per figure in `golden`; a golden file that is not an object of such entries is one
// failed check naming `golden_file`.
std::vector<CheckResult> compare_golden(const nlohmann::json& golden, const RunFacts& f, const std::string& golden_file);

// Facts from a monitor report (monitor/node/monitor_node.h report()); the log-derived facts
// (designs, rejections) are filled by facts_from_logs.
void facts_from_report(const nlohmann::json& report, RunFacts& f);
// designer.log / stage_sim.log lines ("published filter set N", "failed:", "rejected ...").
void facts_from_logs(const std::string& designer_log, const std::string& stage_sim_log, RunFacts& f);

}  // namespace scantwin::monitor
