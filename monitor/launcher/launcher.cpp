#include "monitor/launcher/launcher.h"
#include "monitor/launcher/process.h"
#include "monitor/launcher/run_report.h"

#include <fcntl.h>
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
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "twin/axes.h"

extern char** environ;

namespace scantwin::monitor {

namespace fs = std::filesystem;
using nlohmann::json;
using Clock = std::chrono::steady_clock;

void LauncherOptions::validate() const {
  if (scenario_file.empty()) throw std::invalid_argument("twin run: a scenario file is required");
  if (!fs::is_regular_file(scenario_file)) throw std::invalid_argument(scenario_file + ":0: cannot open the scenario file");
  if (scans < 1) throw std::invalid_argument("--scans must be >= 1");
  if (after_filter < 0 || after_filter > scans) throw std::invalid_argument("--after-filter must be in 0..--scans");
  if (!(timeout_s > 0.0)) throw std::invalid_argument("--timeout must be > 0 s");
  if (!(grace_s > 0.0)) throw std::invalid_argument("--grace must be > 0 s");
  if (domain < -1 || domain > 232) throw std::invalid_argument("--domain must be in 0..232");
  for (const auto* p : {&stage_sim_exe, &designer_exe, &monitor_exe})
    if (p->empty() || access(p->c_str(), X_OK) != 0)
      throw std::invalid_argument("executable '" + *p + "' not found (see --stage-sim/--designer/--monitor)");
}

namespace {

struct Child {
  std::string name;
  pid_t pid = -1;
  bool running = false;
  int status = 0;  // waitpid status once exited
  std::string describe() const {
    if (WIFEXITED(status)) return "exited with status " + std::to_string(WEXITSTATUS(status));
    if (WIFSIGNALED(status)) return std::string("killed by signal ") + strsignal(WTERMSIG(status));
    return "ended";
  }
};

Child spawn(const std::string& name, const std::vector<std::string>& args, const fs::path& log) {
  Child c;
  c.name = name;
  c.pid = spawn_logged(args, log);
  c.running = true;
  return c;
}

bool poll(Child& c) {  // true when it has just exited
  if (!c.running) return false;
  int st = 0;
  if (waitpid(c.pid, &st, WNOHANG) == c.pid) {
    c.running = false;
    c.status = st;
    return true;
  }
  return false;
}

void terminate(Child& c, double grace_s) {
  if (!c.running) return;
  kill(c.pid, SIGTERM);
  const auto end = Clock::now() + std::chrono::duration<double>(grace_s);
  while (Clock::now() < end) {
    if (poll(c)) return;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  std::fprintf(stderr, "twin run: %s did not stop within %.0f s of SIGTERM; sending SIGKILL\n", c.name.c_str(), grace_s);
  kill(c.pid, SIGKILL);
  int st = 0;
  waitpid(c.pid, &st, 0);
  c.running = false;
  c.status = st;
}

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

double dominant_x_hz(const json& report) {
  if (!report.contains("scans")) return 0.0;
  for (const auto& s : report.at("scans"))
    if (s.value("design_id", 1) == 0 && s.contains("dominant_x_hz")) return s["dominant_x_hz"].get<double>();
  return 0.0;
}

std::string fmt(const char* f, double a) {
  char b[64];
  std::snprintf(b, sizeof b, f, a);
  return b;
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
        o << "  " << axis_name(a) << ": omega " << fmt("%.4g", w) << " rad/s (" << fmt("%.4g", w / (2 * M_PI))
          << " Hz), rho " << fmt("%.5g", p["rho"].get<double>()) << ", eta " << fmt("%.5g", p["eta"].get<double>())
          << ", peak gain " << fmt("%.3g", p["rho"].get<double>() / p["eta"].get<double>()) << ", alpha "
          << fmt("%.5g", (*fsj)["axes"][axis_name(a)]["alpha"].get<double>()) << "\n";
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
        o << fmt("   %11.4f", pr["without"].get<double>()) << " -> " << fmt("%.4f", pr["with"].get<double>());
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
        o << "; x " << fmt("%.4g", p["omega_rad_s"].get<double>() / (2 * M_PI)) << " Hz, rho "
          << fmt("%.4g", p["rho"].get<double>()) << ", eta " << fmt("%.4g", p["eta"].get<double>());
      o << ")";
    }
    o << ": x " << fmt("%.4f", b) << " -> " << fmt("%.4f", af) << " (" << fmt("%+.1f", b > 0 ? 100.0 * (af - b) / b : 0.0)
      << " %, " << c["scans_before"] << " vs " << c["scans_after"] << " scans)";
    if (f2 != nullptr && (*f2)["axes"]["x"]["predicted_rms"]["with"].get<double>() > 0.0)
      o << ", eq. 29 " << fmt("%.4f", (*f2)["axes"]["x"]["predicted_rms"]["with"].get<double>());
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
  out.push_back({"x RMS lower by >= " + fmt("%.0f", 100 * e.min_x_improvement) + " %: " + fmt("%.4f", before) + " -> " +
                     fmt("%.4f", after) + " count (" + fmt("%+.1f", -100 * red) + " %)",
                 red >= e.min_x_improvement});
  const json* fsj = filter_set(report, (*ch)["to_design"].get<unsigned>());
  if (fsj == nullptr) {
    out.push_back({"the applied filter set was seen on the filter topic", false});
    return out;
  }
  const double pred = (*fsj)["axes"]["x"]["predicted_rms"]["with"].get<double>();
  const double dev = pred > 0 ? (after - pred) / pred : INFINITY;
  out.push_back({"x RMS after within " + fmt("%.0f", 100 * e.prediction_tolerance) + " % of the eq. 29 prediction " +
                     fmt("%.4f", pred) + ": " + fmt("%+.1f", 100 * dev) + " %",
                 pred > 0 && std::abs(dev) <= e.prediction_tolerance});
  const auto& xf = (*fsj)["axes"]["x"]["filters"];
  const double fd = dominant_x_hz(report);
  if (xf.empty() || fd <= 0.0) {
    out.push_back({"x filter near the dominant x error frequency (no x filter or no unfiltered scan)", false});
  } else {
    const double ff = xf[0]["omega_rad_s"].get<double>() / (2 * M_PI);
    out.push_back({"x filter at " + fmt("%.3f", ff) + " Hz within " + fmt("%.0f", 100 * e.omega_tolerance) +
                       " % of the dominant x error frequency " + fmt("%.3f", fd) + " Hz",
                   std::abs(ff - fd) <= e.omega_tolerance * fd});
  }
  const auto& st = report["stream"];
  const auto gaps = st.value("sequence_gaps", 0ull), lost = st.value("reader_lost_samples", 0ull);
  out.push_back({"no lost error chunks (" + std::to_string(gaps) + " sequence gaps, " + std::to_string(lost) +
                     " lost samples reported by Fast DDS)",
                 gaps == 0 && lost == 0});
  return out;
}

int run_twin(const LauncherOptions& o, const std::atomic<bool>* stop) {
  o.validate();
  const int domain = o.domain >= 0 ? o.domain : 100 + static_cast<int>(getpid() % 100);
  const fs::path run = o.run_dir.empty()
                           ? fs::path("runs") / (fs::path(o.scenario_file).stem().string() + "-" + utc_stamp())
                           : fs::path(o.run_dir);
  fs::create_directories(run / "logs");
  const fs::path report_dir = run / "report";
  const std::string scen = fs::absolute(o.scenario_file).string();

  const std::vector<std::string> mon = {o.monitor_exe, "--domain", std::to_string(domain), "--scans",
                                        std::to_string(o.scans), "--after-filter", std::to_string(o.after_filter),
                                        "--timeout", fmt("%.0f", o.timeout_s), "--out", report_dir.string()};
  std::vector<std::string> des = {o.designer_exe, "serve", "--domain", std::to_string(domain)};
  if (!o.design_config.empty()) {
    des.push_back("--config");
    des.push_back(fs::absolute(o.design_config).string());
  }
  std::vector<std::string> sim = {o.stage_sim_exe, "serve", "--scenario", scen, "--domain", std::to_string(domain),
                                  "--speed", o.speed, "--wait-readers", "2"};
  if (o.repeat_disturbance) sim.push_back("--repeat-disturbance");
  {
    std::ofstream f(run / "commands.txt");
    f << "# DDS domain " << domain << "\n" << join(mon) << "\n" << join(des) << "\n" << join(sim) << "\n";
  }
  std::printf("twin run: scenario %s, DDS domain %d, run folder %s\n", o.scenario_file.c_str(), domain, run.c_str());
  std::fflush(stdout);

  std::vector<Child> kids;
  try {
    kids.push_back(spawn("monitor", mon, run / "logs" / "monitor.log"));
    kids.push_back(spawn("designer", des, run / "logs" / "designer.log"));
    kids.push_back(spawn("stage_sim", sim, run / "logs" / "stage_sim.log"));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "twin run: %s\n", e.what());
    for (auto& k : kids) terminate(k, o.grace_s);
    return 5;
  }
  Child& monitor = kids[0];
  std::string died;
  bool interrupted = false;
  const auto t0 = Clock::now();
  auto last_note = t0;
  while (true) {
    if (poll(monitor)) break;
    for (std::size_t i = 1; i < kids.size(); ++i)
      if (poll(kids[i])) died = kids[i].name + " " + kids[i].describe();
    if (!died.empty()) break;
    if (stop != nullptr && stop->load()) {
      interrupted = true;
      break;
    }
    if (Clock::now() - last_note > std::chrono::seconds(30)) {
      last_note = Clock::now();
      std::printf("twin run: %.0f s, waiting for %d scans (%d with a filter); see %s/logs\n",
                  std::chrono::duration<double>(Clock::now() - t0).count(), o.scans, o.after_filter, run.c_str());
      std::fflush(stdout);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  // Stop the twin and the designer first, then the monitor (it writes the report on SIGTERM).
  for (std::size_t i = kids.size(); i-- > 1;) terminate(kids[i], o.grace_s);
  terminate(monitor, o.grace_s);
  std::string stops;
  bool clean_stop = true;
  for (const auto& k : kids) {
    const bool ok = WIFEXITED(k.status) && (WEXITSTATUS(k.status) == 0 || (&k == &monitor && WEXITSTATUS(k.status) == 3));
    clean_stop = clean_stop && ok;
    stops += "  " + k.name + ": " + k.describe() + "\n";
  }

  std::ostringstream sum;
  sum << "twin run: scenario " << o.scenario_file << ", DDS domain " << domain << ", "
      << fmt("%.1f", std::chrono::duration<double>(Clock::now() - t0).count()) << " s\n";
  json report;
  bool have_report = false;
  try {
    std::ifstream f(report_dir / "report.json");
    if (f) {
      report = json::parse(f);
      have_report = true;
    }
  } catch (const std::exception& e) {
    sum << "cannot read " << (report_dir / "report.json").string() << ": " << e.what() << "\n";
  }
  int rc = 0;
  if (have_report) {
    sum << format_summary(report);
    if (!report.value("rejected", json::array()).empty()) {
      sum << "Rejected filter sets:\n";
      for (const auto& r : report["rejected"]) sum << "  " << r["text"].get<std::string>() << "\n";
    }
  }
  sum << "Processes:\n" << stops;
  if (!died.empty()) {
    sum << "FAILED: " << died << " before the scans were complete\n";
    rc = 5;
  } else if (interrupted) {
    sum << "interrupted\n";
    rc = 1;
  } else if (!WIFEXITED(monitor.status) || WEXITSTATUS(monitor.status) != 0) {
    sum << "FAILED: the monitor did not see " << o.scans << " scans (" << o.after_filter
        << " with a filter) in time: " << monitor.describe() << "\n";
    rc = 3;
  } else if (!have_report) {
    rc = 1;
  }
  if (rc == 0 && !clean_stop) {
    sum << "FAILED: a process did not stop cleanly\n";
    rc = 5;
  }
  if (rc == 0 && o.expect.enabled) {
    sum << "Expectations:\n";
    bool all = true;
    for (const auto& r : evaluate_expectations(report, o.expect)) {
      sum << "  [" << (r.passed ? "PASS" : "FAIL") << "] " << r.text << "\n";
      all = all && r.passed;
    }
    if (!all) rc = 4;
  }
  if (have_report) {
    const RunReportResult html = write_run_report(report_dir.string(), o.design_config, (run / "report.html").string(),
                                                  "ScanTwin run: " + fs::path(o.scenario_file).stem().string());
    sum << (html.written ? "HTML report: " : "") << html.message << "\n";
    if (!html.written && rc == 0) {
      sum << "FAILED: the run's HTML report could not be made\n";
      rc = 1;
    }
  }
  sum << "Report: " << report_dir.string() << " (report.json, rms_scans.csv, rms_before_after.csv, filters.csv, "
      << "events.csv, rejected.csv; as recorded: plant.csv, controller.csv, errors_before.csv, errors_after.csv, "
      << "filter.json for an offline re-design); logs: " << (run / "logs").string() << "\n";
  std::fputs(sum.str().c_str(), stdout);
  std::fflush(stdout);
  std::ofstream(run / "summary.txt") << sum.str();
  return rc;
}

}  // namespace scantwin::monitor
