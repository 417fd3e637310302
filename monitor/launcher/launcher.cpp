#include "monitor/launcher/launcher.h"
#include "monitor/launcher/process.h"
#include "monitor/launcher/run_isolation.h"
#include "monitor/launcher/run_report.h"
#include "monitor/launcher/supervise.h"
#include "monitor/node/monitor_record.h"
#include "twin/io/mat/run_mat.h"

#include <errno.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <utility>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <thread>

#include <yaml-cpp/yaml.h>

#include "designer/io/design_yaml.h"
#include "stage_sim/scenario/scenario_yaml.h"
#include "twin/axes.h"
#include "twin/format.h"

extern char** environ;

namespace scantwin::monitor {

namespace fs = std::filesystem;
using nlohmann::json;
using Clock = std::chrono::steady_clock;

namespace {

// The scenario's top-level `design:` block (design.yaml settings for the designer, as `twin regress`
// uses it), as YAML text; empty when the scenario has none.
std::string scenario_design_block(const std::string& scenario_file, int* line = nullptr) {
  const YAML::Node root = YAML::LoadFile(scenario_file);  // read by load_scenario_file before: valid YAML
  const YAML::Node d = root["design"];
  if (!d) return {};
  if (line != nullptr) *line = d.Mark().line + 1;
  YAML::Emitter em;
  em << d;
  return std::string(em.c_str()) + "\n";
}

}  // namespace

void LauncherOptions::validate() const {
  if (scenario_file.empty()) throw std::invalid_argument("twin run: a scenario file is required");
  if (extra_error_readers < 0 || extra_error_readers > 64)
    throw std::invalid_argument("--extra-readers must be in 0..64, got " + std::to_string(extra_error_readers));
  // A directory, FIFO or device as SCENARIO is named as such by the scenario loader below
  // (twin/io/input_file.h); only a missing path is reported here, before the flags.
  std::error_code exists_ec;
  if (!fs::exists(fs::symlink_status(scenario_file, exists_ec)))
    throw std::invalid_argument(scenario_file + ":0: cannot open the scenario file");
  if (scans < 1) throw std::invalid_argument("--scans must be >= 1");
  restart.validate();
  if (after_filter < 0 || after_filter > scans) throw std::invalid_argument("--after-filter must be in 0..--scans");
  // The monitor gets whole seconds, and its 0 means "never": below 1 s a timeout would vanish.
  if (!(timeout_s >= 1.0 && timeout_s <= 1e6)) throw std::invalid_argument("--timeout must be in 1..1e6 s");
  // A grace of inf would never send SIGKILL to a process that ignores SIGTERM (a hang).
  if (!(grace_s > 0.0 && grace_s <= 3600.0)) throw std::invalid_argument("--grace must be in (0, 3600] s");
  // NaN or a negative bound would turn every check of the run into a FAIL (exit 4) after the whole run.
  if (!(expect.min_x_improvement >= 0.0 && expect.min_x_improvement < 1.0))
    throw std::invalid_argument("--expect-improvement must be in [0, 1)");
  if (!(expect.prediction_tolerance > 0.0 && expect.prediction_tolerance <= 10.0))
    throw std::invalid_argument("--expect-prediction must be in (0, 10]");
  if (!(expect.omega_tolerance > 0.0 && expect.omega_tolerance <= 1.0))
    throw std::invalid_argument("--expect-omega must be in (0, 1]");
  if (domain < -1 || domain > 232) throw std::invalid_argument("--domain must be in 0..232");
  validate_run_security(*this);
  if (speed != "max") {
    std::size_t pos = 0;
    double v = 0.0;
    try {
      v = std::stod(speed, &pos);
    } catch (const std::exception&) {
      pos = 0;
    }
    if (pos == 0 || pos != speed.size() || !(v > 0.0) || !std::isfinite(v))
      throw std::invalid_argument("--speed: expected 'max' or a number > 0, got '" + speed + "'");
  }
  if (!run_dir.empty()) {
    std::error_code ec;
    if (fs::exists(fs::symlink_status(run_dir, ec)) && !fs::is_directory(run_dir, ec))
      throw std::invalid_argument("--run-dir " + run_dir + ": exists and is not a directory");
    if (fs::exists(fs::path(run_dir) / "commands.txt", ec))
      throw std::invalid_argument("--run-dir " + run_dir + ": holds a run already (commands.txt); choose a new folder");
  }
  // The children would find a bad file only after they were started: read them here (FILE:LINE lines).
  (void)stage_sim::load_scenario_file(scenario_file);
  if (!design_config.empty()) {
    (void)designer::load_design_yaml(design_config);
  } else {
    int line = 0;
    const std::string block = scenario_design_block(scenario_file, &line);
    try {
      if (!block.empty())
        (void)designer::parse_design_yaml_text(block, scenario_file + " (design: block from line " + std::to_string(line) + ")");
    } catch (const std::exception& e) {
      throw std::invalid_argument(e.what());
    }
  }
  for (const auto* p : {&stage_sim_exe, &designer_exe, &monitor_exe})
    if (p->empty() || access(p->c_str(), X_OK) != 0)
      throw std::invalid_argument("executable '" + *p + "' not found (see --stage-sim/--designer/--monitor)");
}

namespace {

using Child = SupervisedChild;

std::string join(const std::vector<std::string>& a) {
  std::string s;
  for (const auto& x : a) s += (s.empty() ? "" : " ") + x;
  return s;
}

// The first change away from "no filter" (design 0), or nullptr.
const json* first_filter_change(const json& report) {
  if (!report.contains("changes")) return nullptr;
  for (const auto& c : report.at("changes"))
    if (c.value("from_design", 1) == 0 && c.value("to_design", 0) != 0) return &c;
  return nullptr;
}

const json* filter_set(const json& report, unsigned id) {
  if (!report.contains("filters")) return nullptr;
  for (const auto& f : report.at("filters"))
    if (f.value("design_id", 0u) == id) return &f;
  return nullptr;
}

// The dominant x error frequency of unfiltered scan `scan_id`, else of the first unfiltered scan:
// {Hz, the scan's id}; {0, 0}: none. The x error of paper_x_axis has two near-equal lines (6.54 and
// 7.5 Hz): which one leads depends on the scan, so a filter is compared with the scan it was designed from.
std::pair<double, unsigned> dominant_x_hz(const json& report, unsigned scan_id) {
  if (!report.contains("scans")) return {0.0, 0};
  for (const auto& s : report.at("scans"))
    if (s.value("scan_id", 0u) == scan_id && s.value("design_id", 1) == 0 && s.contains("dominant_x_hz"))
      return {s["dominant_x_hz"].get<double>(), scan_id};
  for (const auto& s : report.at("scans"))
    if (s.value("design_id", 1) == 0 && s.contains("dominant_x_hz"))
      return {s["dominant_x_hz"].get<double>(), s.value("scan_id", 0u)};
  return {0.0, 0};
}

}  // namespace

std::string format_summary(const json& report) {
  std::ostringstream o;
  const json* ch = first_filter_change(report);
  if (ch == nullptr) {
    o << "no filter change was seen: " << report.value("scans", json::array()).size() << " scans, all with design "
      << (report["scans"].empty() ? 0u : report["scans"].back().value("design_id", 0u)) << "\n";
    return o.str();
  }
  const unsigned id = (*ch)["to_design"].get<unsigned>();
  const json* fsj = filter_set(report, id);
  o << "Filter set " << id;
  if (fsj != nullptr) {
    o << " (designer '" << (*fsj)["designer"].get<std::string>() << "', from scan " << (*fsj)["based_on_scan"] << "):\n";
    for (int a = 0; a < kNumAxes; ++a)
      for (const auto& p : (*fsj)["axes"][axis_name(a)]["filters"]) {
        const double w = p["omega_rad_s"].get<double>();
        o << "  " << axis_name(a) << ": omega " << format_c("%.4g", w) << " rad/s (" << format_c("%.4g", w / (2 * M_PI))
          << " Hz), rho " << format_c("%.5g", p["rho"].get<double>()) << ", eta " << format_c("%.5g", p["eta"].get<double>())
          << ", peak gain " << format_c("%.3g", p["rho"].get<double>() / p["eta"].get<double>()) << ", alpha "
          << format_c("%.5g", (*fsj)["axes"][axis_name(a)]["alpha"].get<double>()) << "\n";
      }
    for (int a = 0; a < kNumAxes; ++a)  // the lead/lag after an axis' peaks (report.json "compensator")
      if (const json& c = (*fsj)["axes"][axis_name(a)].value("compensator", json(nullptr)); c.is_object()) {
        const double wz = c["w_z_rad_s"].get<double>(), wp = c["w_p_rad_s"].get<double>();
        o << "  " << axis_name(a) << ": " << c["kind"].get<std::string>() << " (1 + s/w_z)/(1 + s/w_p), w_z "
          << format_c("%.4g", wz) << " rad/s (" << format_c("%.4g", wz / (2 * M_PI)) << " Hz), w_p " << format_c("%.4g", wp)
          << " rad/s (" << format_c("%.4g", wp / (2 * M_PI)) << " Hz), high-frequency gain w_p/w_z "
          << format_c("%.3g", wp / wz) << "\n";
      }
  } else {
    o << " (not seen on the filter topic)\n";
  }
  o << "RMS tracking error (count), " << (*ch)["scans_before"] << " scan(s) without filter vs "
    << (*ch)["scans_after"] << " scan(s) with filter set " << id << ":\n";
  o << "  axis      before       after   change   eq.29 without -> with\n";
  for (int a = 0; a < kNumAxes; ++a) {
    const std::string n = axis_name(a);
    const double b = (*ch)["rms_before"][n].get<double>(), af = (*ch)["rms_after"][n].get<double>();
    char line[160];
    std::snprintf(line, sizeof line, "  %-4s %11.4f %11.4f %+7.1f %%", n.c_str(), b, af, b > 0 ? 100.0 * (af - b) / b : 0.0);
    o << line;
    if (fsj != nullptr) {
      const auto& pr = (*fsj)["axes"][n]["predicted_rms"];
      if (pr["with"].get<double>() > 0.0)
        o << format_c("   %11.4f", pr["without"].get<double>()) << " -> " << format_c("%.4f", pr["with"].get<double>());
    }
    o << "\n";
  }
  // Later changes (a redesign while a filter ran, e.g. after a scan-velocity change): one line each.
  bool later = false;
  for (const auto& c : report.at("changes")) {
    if (&c == ch || c.value("to_design", 0u) == 0u) continue;
    if (!later) o << "Later filter changes (x RMS, count, scans with the old set vs with the new one):\n";
    later = true;
    const unsigned to = c["to_design"].get<unsigned>();
    const double b = c["rms_before"]["x"].get<double>(), af = c["rms_after"]["x"].get<double>();
    o << "  set " << c["from_design"].get<unsigned>() << " -> " << to;
    const json* f2 = filter_set(report, to);
    if (f2 != nullptr) {
      o << " (from scan " << (*f2)["based_on_scan"];
      for (const auto& p : (*f2)["axes"]["x"]["filters"])
        o << "; x " << format_c("%.4g", p["omega_rad_s"].get<double>() / (2 * M_PI)) << " Hz, rho "
          << format_c("%.4g", p["rho"].get<double>()) << ", eta " << format_c("%.4g", p["eta"].get<double>());
      o << ")";
    }
    o << ": x " << format_c("%.4f", b) << " -> " << format_c("%.4f", af) << " (" << format_c("%+.1f", b > 0 ? 100.0 * (af - b) / b : 0.0)
      << " %, " << c["scans_before"] << " vs " << c["scans_after"] << " scans)";
    if (f2 != nullptr && (*f2)["axes"]["x"]["predicted_rms"]["with"].get<double>() > 0.0)
      o << ", eq. 29 " << format_c("%.4f", (*f2)["axes"]["x"]["predicted_rms"]["with"].get<double>());
    o << "\n";
  }
  return o.str();
}

std::vector<ExpectationResult> evaluate_expectations(const json& report, const Expectations& e) {
  std::vector<ExpectationResult> out;
  const json* ch = first_filter_change(report);
  if (ch == nullptr) {
    out.push_back({"a designed filter set was applied by the twin", false});
    return out;
  }
  out.push_back({"a designed filter set was applied by the twin (design " + std::to_string((*ch)["to_design"].get<unsigned>()) + ")", true});
  const double before = (*ch)["rms_before"]["x"].get<double>(), after = (*ch)["rms_after"]["x"].get<double>();
  const double red = before > 0 ? (before - after) / before : 0.0;
  out.push_back({"x RMS lower by >= " + format_c("%.0f", 100 * e.min_x_improvement) + " %: " + format_c("%.4f", before) + " -> " +
                     format_c("%.4f", after) + " count (" + format_c("%+.1f", -100 * red) + " %)",
                 red >= e.min_x_improvement});
  const json* fsj = filter_set(report, (*ch)["to_design"].get<unsigned>());
  if (fsj == nullptr) {
    out.push_back({"the applied filter set was seen on the filter topic", false});
    return out;
  }
  const double pred = (*fsj)["axes"]["x"]["predicted_rms"]["with"].get<double>();
  const double dev = pred > 0 ? (after - pred) / pred : INFINITY;
  out.push_back({"x RMS after within " + format_c("%.0f", 100 * e.prediction_tolerance) + " % of the eq. 29 prediction " +
                     format_c("%.4f", pred) + ": " + format_c("%+.1f", 100 * dev) + " %",
                 pred > 0 && std::abs(dev) <= e.prediction_tolerance});
  const auto& xf = (*fsj)["axes"]["x"]["filters"];
  const unsigned based_on = fsj->value("based_on_scan", 0u);
  const auto [fd, fd_scan] = dominant_x_hz(report, based_on);
  if (xf.empty() || fd <= 0.0) {
    out.push_back({"x filter near the dominant x error frequency (no x filter or no unfiltered scan)", false});
  } else {
    const double ff = xf[0]["omega_rad_s"].get<double>() / (2 * M_PI);
    out.push_back({"x filter at " + format_c("%.3f", ff) + " Hz within " + format_c("%.0f", 100 * e.omega_tolerance) +
                       " % of the dominant x error frequency " + format_c("%.3f", fd) + " Hz (scan " +
                       std::to_string(fd_scan) +
                       (fd_scan == based_on ? ", which it was designed from)" : ", the first unfiltered one recorded)"),
                   std::abs(ff - fd) <= e.omega_tolerance * fd});
  }
  const auto& st = report["stream"];
  const auto gaps = st.value("sequence_gaps", 0ull), lost = st.value("reader_lost_samples", 0ull);
  out.push_back({"no lost error chunks (" + std::to_string(gaps) + " sequence gaps, " + std::to_string(lost) +
                     " lost samples reported by Fast DDS)",
                 gaps == 0 && lost == 0});
  return out;
}

namespace {

struct ChildCommands {
  std::vector<std::string> monitor, designer, stage_sim;
  std::vector<std::string> monitor_restart;  // the monitor again: continues its record
};

// What supervision adds (monitor/launcher/supervise.h): stage_sim keeps its state (the accepted
// filter set, the last scan) in RUN/state/, a restarted monitor continues its record.
void add_supervision_args(ChildCommands& c, const fs::path& run) {
  c.stage_sim.insert(c.stage_sim.end(), {"--state", (run / "state" / "stage_sim.json").string()});
  c.monitor_restart = c.monitor;
  c.monitor_restart.push_back("--resume");
}

ChildCommands child_commands(const LauncherOptions& o, int domain, const fs::path& report_dir) {
  ChildCommands c;
  c.monitor = {o.monitor_exe, "--domain", std::to_string(domain), "--scans", std::to_string(o.scans),
               "--after-filter", std::to_string(o.after_filter), "--timeout", format_c("%.0f", o.timeout_s),
               "--out", report_dir.string()};
  if (!o.http.empty()) {
    c.monitor.insert(c.monitor.end(), {"--http", o.http});
    if (o.http_allow_remote) c.monitor.push_back("--http-allow-remote");
  }
  c.designer = {o.designer_exe, "serve", "--domain", std::to_string(domain)};
  if (!o.design_config.empty()) {
    c.designer.push_back("--config");
    c.designer.push_back(fs::absolute(o.design_config).string());
  }
  c.stage_sim = {o.stage_sim_exe, "serve", "--scenario", fs::absolute(o.scenario_file).string(), "--domain",
                 std::to_string(domain), "--speed", o.speed, "--wait-readers", std::to_string(2 + o.extra_error_readers),
                 "--wait-reader-roles", "designer,monitor"};
  if (o.repeat_disturbance) c.stage_sim.push_back("--repeat-disturbance");
  add_supervision_args(c, report_dir.parent_path());
  return c;
}

// How the wait for the monitor ended.
struct WaitEnd {
  std::string died;  // "<name> <how>" of a child that ended and was not restarted (budget used up)
  bool interrupted = false;
};

// The twin and the designer first, then the monitor (it writes the report on SIGTERM).
// Returns the process lines of the summary; `unclean` names each one that was running and did not
// exit cleanly ("stage_sim killed by signal Killed (...)"; empty: all clean). The monitor's status 3,
// "timed out", counts as clean here: it is reported on its own.
std::string stop_children(std::vector<Child>& kids, double grace_s, std::string& unclean) {
  std::vector<bool> was_running;
  for (const auto& k : kids) was_running.push_back(k.running);
  for (std::size_t i = kids.size(); i-- > 1;) kids[i].terminate(grace_s);
  kids[0].terminate(grace_s);
  std::string stops;
  unclean.clear();
  for (std::size_t i = 0; i < kids.size(); ++i) {
    const Child& k = kids[i];
    const bool ok =
        WIFEXITED(k.status) && (WEXITSTATUS(k.status) == 0 || (i == 0 && WEXITSTATUS(k.status) == 3));
    std::string how = k.describe();
    if (k.killed_after_grace)
      how += " (no exit within " + format_c("%.0f", grace_s) + " s of SIGTERM; its threads' stacks are in " +
             k.log.string() + ")";
    else if (k.stop_s >= 0.0)
      how += ", " + format_c("%.1f", k.stop_s) + " s after SIGTERM";
    if (was_running[i] && !ok) unclean += (unclean.empty() ? "" : "; ") + k.name + " " + how;
    stops += "  " + k.name + ": " + (was_running[i] || i == 0 ? how : "not running at the end (" + how + ")") +
             (k.restarts > 0 ? ", restarted " + std::to_string(k.restarts) + " time(s)" : "") + "\n";
  }
  return stops;
}

// Scans in the monitor's report (0 without one).
std::size_t recorded_scans(const json* report) {
  return report != nullptr && report->contains("scans") ? (*report)["scans"].size() : 0;
}

// The exit status (launcher.h) from how the run ended; writes the FAILED line.
int run_status(const WaitEnd& w, const Child& monitor, const json* report, const std::string& unclean,
               const LauncherOptions& o, std::ostream& sum) {
  int rc = 0;
  if (!w.died.empty()) {
    sum << "FAILED: " << w.died << "; the run was stopped with " << recorded_scans(report) << " of " << o.scans
        << " scans recorded\n";
    rc = 5;
  } else if (w.interrupted) {
    sum << "interrupted\n";
    rc = 1;
  } else if (!WIFEXITED(monitor.status) || WEXITSTATUS(monitor.status) != 0) {
    sum << "FAILED: the monitor did not see " << o.scans << " scans (" << o.after_filter
        << " with a filter) in time: " << monitor.describe() << "\n";
    rc = 3;
  } else if (report == nullptr) {
    rc = 1;
  }
  if (rc == 0 && !unclean.empty()) {
    sum << "FAILED: a process did not stop cleanly: " << unclean << "\n";
    rc = 5;
  }
  return rc;
}

bool read_report(const fs::path& report_dir, json& report, std::ostream& sum) {
  try {
    std::ifstream f(report_dir / "report.json");
    if (f) {
      report = json::parse(f);
      return true;
    }
  } catch (const std::exception& e) {
    sum << "cannot read " << (report_dir / "report.json").string() << ": " << e.what() << "\n";
  }
  return false;
}

// The report's part of the summary: the filter change, the rejected sets.
void summarize_report(const json& report, std::ostream& sum) {
  sum << format_summary(report);
  if (!report.value("rejected", json::array()).empty()) {
    sum << "Rejected filter sets:\n";
    for (const auto& r : report["rejected"]) sum << "  " << r["text"].get<std::string>() << "\n";
  }
  if (!report.value("reverted", json::array()).empty()) {
    sum << "Reverted after probation (stage_sim):\n";
    for (const auto& r : report["reverted"]) sum << "  " << r["text"].get<std::string>() << "\n";
  }
}

// 4 when an expectation failed, else rc.
int check_expectations(const json& report, const Expectations& e, int rc, std::ostream& sum) {
  sum << "Expectations:\n";
  bool all = true;
  for (const auto& r : evaluate_expectations(report, e)) {
    sum << "  [" << (r.passed ? "PASS" : "FAIL") << "] " << r.text << "\n";
    all = all && r.passed;
  }
  return all ? rc : 4;
}

// Fills `kids` (the monitor first: the error stream is VOLATILE) and starts them; throws
// std::runtime_error, the ones started so far left in `kids` to be stopped.
void start_children(std::vector<Child>& kids, const ChildCommands& cmd, const fs::path& run) {
  fs::create_directories(run / "state");
  kids.assign(3, Child{});
  kids[0].name = "monitor";
  kids[0].args = cmd.monitor;
  kids[0].restart_args = cmd.monitor_restart;
  kids[1].name = "designer";
  kids[1].args = cmd.designer;
  kids[2].name = "stage_sim";
  kids[2].args = cmd.stage_sim;
  for (auto& k : kids) k.log = run / "logs" / (k.name + ".log");
  for (auto& k : kids) k.start();
}

// Supervises until the monitor is done (supervise.h); one stdout line per death and restart.
WaitEnd supervise_children(std::vector<Child>& kids, const LauncherOptions& o, const fs::path& run,
                           const std::atomic<bool>* stop, Clock::time_point t0) {
  auto last_note = t0;
  const SuperviseEnd e = supervise(
      kids, {0, 3}, o.restart, stop,
      [](const std::string& line) {
        std::printf("twin run: %s\n", line.c_str());
        std::fflush(stdout);
      },
      [&] {
        if (Clock::now() - last_note > std::chrono::seconds(30)) {
          last_note = Clock::now();
          std::printf("twin run: %.0f s, waiting for %d scans (%d with a filter); see %s/logs\n",
                      std::chrono::duration<double>(Clock::now() - t0).count(), o.scans, o.after_filter, run.c_str());
          std::fflush(stdout);
        }
      });
  WaitEnd w;
  w.died = e.gave_up;
  w.interrupted = e.interrupted;
  return w;
}

// The monitor's report.json; when the monitor did not end by itself (killed, or not restarted) or
// left no report, the report is rebuilt from its append-only record (monitor_record.h), marked
// incomplete.
bool read_or_rebuild_report(const fs::path& report_dir, const Child& monitor, json& report, std::ostream& sum) {
  const bool ended_itself = WIFEXITED(monitor.status) && (WEXITSTATUS(monitor.status) == 0 || WEXITSTATUS(monitor.status) == 3);
  if (!ended_itself || !fs::is_regular_file(report_dir / "report.json")) {
    try {
      if (rebuild_report_from_record(report_dir.string(),
                                     "the monitor " + monitor.describe() + " before it wrote its report"))
        sum << "Report rebuilt from the monitor's record (" << (report_dir / "record.jsonl").string() << ")\n";
    } catch (const std::exception& e) {
      sum << "cannot rebuild the report from the monitor's record: " << e.what() << "\n";
    }
  }
  return read_report(report_dir, report, sum);
}

// The "Supervision:" lines; returns the number of restarts.
int summarize_supervision(const std::vector<Child>& kids, std::ostream& sum) {
  int restarts = 0;
  for (const auto& k : kids) restarts += k.restarts;
  bool any = false;
  for (const auto& k : kids) any = any || !k.history.empty();
  if (!any) {
    sum << "Supervision: no process ended before the run did\n";
    return restarts;
  }
  sum << "Supervision (" << restarts << " restart(s)):\n";
  for (const auto& k : kids)
    for (const auto& h : k.history) sum << "  " << k.name << " at " << h << "\n";
  return restarts;
}

// 6 instead of 0 when the run passed only after restarts; the INCOMPLETE line of a report with gaps.
int recovered_status(int rc, int restarts, const json* report, std::ostream& sum) {
  if (report != nullptr && !report->value("complete", true)) {
    sum << "INCOMPLETE:";
    for (const auto& r : report->value("incomplete", json::array())) sum << " " << r.get<std::string>() << ";";
    sum << "\n";
  }
  if (rc == 0 && restarts > 0) {
    sum << "RECOVERED: the run passed after " << restarts << " process restart(s) (exit status 6)\n";
    return 6;
  }
  return rc;
}

// The run folder, claimed so that no two runs write into one folder: the default
// runs/<scenario stem>-<UTC time in ms>[-N] is made with mkdir (taken: the next N); a --run-dir may
// exist already (setup.sh and `twin regress` make it or its parent first) but may not hold a run.
// Either way commands.txt is created exclusively as the claim. A --run-dir that is taken or cannot be
// made throws std::invalid_argument.
fs::path claim_run_folder(const LauncherOptions& o) {
  fs::path run;
  if (o.run_dir.empty()) {
    fs::create_directories("runs");
    const std::string base = (fs::path("runs") / (fs::path(o.scenario_file).stem().string() + "-" + utc_stamp_ms())).string();
    for (int i = 1;; ++i) {
      run = i == 1 ? fs::path(base) : fs::path(base + "-" + std::to_string(i));
      if (::mkdir(run.c_str(), 0777) == 0) break;
      if (errno != EEXIST || i >= 1000)
        throw std::runtime_error(run.string() + ": cannot create the run folder: " + std::strerror(errno));
    }
  } else {
    run = o.run_dir;
    std::error_code ec;
    fs::create_directories(run, ec);
    if (ec) throw std::invalid_argument("--run-dir " + o.run_dir + ": cannot create the folder: " + ec.message());
  }
  const int fd = ::open((run / "commands.txt").c_str(), O_WRONLY | O_CREAT | O_EXCL, 0644);
  if (fd < 0) {
    if (errno == EEXIST)
      throw std::invalid_argument("--run-dir " + run.string() + ": holds a run already (commands.txt); choose a new folder");
    throw std::invalid_argument("--run-dir " + run.string() + ": cannot write into the folder: " + std::strerror(errno));
  }
  ::close(fd);
  return run;
}

}  // namespace

int run_twin(const LauncherOptions& o, const std::atomic<bool>* stop) {
  o.validate();
  std::unique_ptr<DomainLock> domain_lock;  // held until the run's processes are gone
  fs::path run;
  RunSecurity security;
  try {
    domain_lock = lock_run_domain(o);  // null when the caller holds it
    run = claim_run_folder(o);
    security = prepare_run_security(o, run);
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "twin run: %s\n", e.what());
    return 2;
  } catch (const std::runtime_error& e) {
    std::fprintf(stderr, "twin run: %s\n", e.what());
    return 1;
  }
  const int domain = domain_lock ? domain_lock->domain() : o.domain;
  fs::create_directories(run / "logs");
  const fs::path report_dir = run / "report";
  // Without --design-config, the scenario's own design: block configures the designer (as in `twin
  // regress`): a cascade scenario is designed as its file says, not with the paper's single filter.
  LauncherOptions with_design = o;
  if (o.design_config.empty()) {
    const std::string block = scenario_design_block(o.scenario_file);
    if (!block.empty()) {
      std::ofstream(run / "design.yaml") << block;
      with_design.design_config = (run / "design.yaml").string();
    }
  }
  ChildCommands cmd = child_commands(with_design, domain, report_dir);
  // The restarted monitor's command (--resume) joins the same run with the same identity.
  for (auto* c : {&cmd.monitor, &cmd.monitor_restart, &cmd.designer, &cmd.stage_sim}) add_run_dds_flags(*c, security);
  {
    std::ofstream f(run / "commands.txt");
    f << "# DDS domain " << domain << ", " << security.describe() << "\n"
      << join(cmd.monitor) << "\n" << join(cmd.designer) << "\n" << join(cmd.stage_sim) << "\n";
  }
  std::printf("twin run: scenario %s, DDS domain %d, run folder %s, %s\n", o.scenario_file.c_str(), domain, run.c_str(),
              security.describe().c_str());
  std::fflush(stdout);

  std::vector<Child> kids;  // the monitor first
  try {
    start_children(kids, cmd, run);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "twin run: %s\n", e.what());
    for (auto& k : kids) k.terminate(o.grace_s);
    return 5;
  }
  const auto t0 = Clock::now();
  const WaitEnd w = supervise_children(kids, o, run, stop, t0);
  std::string unclean;
  const std::string stops = stop_children(kids, o.grace_s, unclean);

  std::ostringstream sum;
  sum << "twin run: scenario " << o.scenario_file << ", DDS domain " << domain << ", "
      << format_c("%.1f", std::chrono::duration<double>(Clock::now() - t0).count()) << " s\n"
      << security.describe() << "\n";
  json report;
  const bool have_report = read_or_rebuild_report(report_dir, kids[0], report, sum);
  if (have_report) summarize_report(report, sum);
  if (have_report) summarize_rejected_samples(report, sum);
  sum << "Processes:\n" << stops;
  const int restarts = summarize_supervision(kids, sum);
  int rc = run_status(w, kids[0], have_report ? &report : nullptr, unclean, o, sum);
  if (rc == 0 && o.expect.enabled) rc = check_expectations(report, o.expect, rc, sum);
  if (have_report) {
    const RunReportResult html = write_run_report(report_dir.string(), with_design.design_config, (run / "report.html").string(),
                                                  "ScanTwin run: " + fs::path(o.scenario_file).stem().string());
    sum << (html.written ? "HTML report: " : "") << html.message << "\n";
    if (!html.written && rc == 0) {
      sum << "FAILED: the run's HTML report could not be made\n";
      rc = 1;
    }
  }
  if (have_report) {  // run.mat: the report folder's files in one MAT v7.3 file (twin/io/mat/run_mat.h)
    const auto mat = scantwin::io::mat::write_run_mat(report_dir.string(), (run / "run.mat").string(),
                                                      "ScanTwin run: " + fs::path(o.scenario_file).stem().string());
    sum << (mat.written ? "MAT file: " : "") << mat.message << "\n";
    if (!mat.written && rc == 0) {
      sum << "FAILED: the run's MAT file could not be made\n";
      rc = 1;
    }
  }
  rc = recovered_status(rc, restarts, have_report ? &report : nullptr, sum);
  sum << "Report: " << report_dir.string() << " (report.json, rms_scans.csv, rms_before_after.csv, filters.csv, "
      << "events.csv, rejected.csv; as recorded: plant.csv, controller.csv, errors_before.csv, errors_after.csv, "
      << "filter.json for an offline re-design); logs: " << (run / "logs").string() << "\n";
  std::fputs(sum.str().c_str(), stdout);
  std::fflush(stdout);
  std::ofstream(run / "summary.txt") << sum.str();
  return rc;
}

}  // namespace scantwin::monitor
