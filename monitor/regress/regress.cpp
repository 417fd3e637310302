#include "monitor/regress/regress.h"

#include "idl/app/data_dirs.h"
#include "monitor/launcher/process.h"
#include "monitor/launcher/run_isolation.h"

#include <CLI/CLI.hpp>
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <thread>

#include "designer/core/constraints.h"
#include "designer/io/design_yaml.h"
#include "designer/core/options.h"
#include "idl/app/cli.h"
#include "idl/fastdds/fastdds_bus.h"
#include "idl/app/node_app.h"
#include "idl/scan_assembler.h"
#include "monitor/node/monitor_node.h"
#include "stage_sim/node/node_filter_check.h"
#include "stage_sim/scenario/scenario_yaml.h"
#include "twin/filter_chain.h"
#include "twin/format.h"
#include "twin/io/data_files.h"

extern char** environ;

namespace scantwin::monitor {

namespace fs = std::filesystem;
using nlohmann::json;
using Clock = std::chrono::steady_clock;

namespace {

std::string fmt(const char* f, double a) { return format_c(f, a); }

std::string read_text(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

std::string scenario_stem(const std::string& file) { return fs::path(file).stem().string(); }

}  // namespace

std::vector<std::string> collect_scenario_files(const std::vector<std::string>& inputs) {
  std::vector<std::string> out;
  for (const auto& in : inputs) {
    if (fs::is_directory(in)) {
      std::vector<std::string> d;
      for (const auto& e : fs::directory_iterator(in))
        if (e.is_regular_file() && e.path().extension() == ".yaml") d.push_back(e.path().string());
      std::sort(d.begin(), d.end());
      if (d.empty()) throw std::invalid_argument(in + ":0: no *.yaml scenario in this directory");
      out.insert(out.end(), d.begin(), d.end());
    } else if (fs::is_regular_file(in)) {
      out.push_back(in);
    } else {
      throw std::invalid_argument(in + ":0: no such scenario file or directory");
    }
  }
  std::vector<std::string> stems;
  for (const auto& f : out) {
    const std::string s = scenario_stem(f);
    if (std::find(stems.begin(), stems.end(), s) != stems.end())
      throw std::invalid_argument(f + ":0: a scenario named '" + s + "' is listed twice");
    stems.push_back(s);
  }
  return out;
}

std::string key_figures(const RunFacts& f) {
  std::string s;
  if (f.changed)
    s += "x " + fmt("%.2f", f.rms_before[0]) + "->" + fmt("%.2f", f.rms_after[0]) + " (" +
         fmt("%+.0f", f.rms_before[0] > 0 ? 100 * (f.rms_after[0] - f.rms_before[0]) / f.rms_before[0] : 0.0) + " %)";
  else if (f.scans > 0)
    s += "no filter applied";
  if (f.filter_hz) s += (s.empty() ? "" : ", ") + std::string("filter ") + fmt("%.3f", *f.filter_hz) + " Hz";
  if (f.predicted_x_with) s += ", eq.29 " + fmt("%.2f", *f.predicted_x_with);
  if (f.circle_worst && f.gershgorin_worst) {
    const bool c = *f.circle_worst >= *f.gershgorin_worst;
    if (std::max(*f.circle_worst, *f.gershgorin_worst) >= -0.01)
      s += std::string(", binds ") + (c ? "eq.20 circle" : "eq.21 Gershgorin");
    else
      s += ", eq.20/21 slack " + fmt("%.2f", -std::max(*f.circle_worst, *f.gershgorin_worst));
  }
  if (f.designs_failed > 0) s += ", infeasible x" + std::to_string(f.designs_failed);
  if (f.rejected > 0) s += ", rejected " + std::to_string(f.rejected);
  if (f.designer_restarts > 0) s += ", designer restarts " + std::to_string(f.designer_restarts);
  s += ", scans " + std::to_string(f.scans) + ", lost " + std::to_string(f.sequence_gaps + f.lost_samples);
  return s;
}

std::string format_table(const std::vector<ScenarioOutcome>& outcomes, double total_s) {
  std::size_t w = 8;
  for (const auto& o : outcomes) w = std::max(w, o.name.size());
  std::ostringstream t;
  char line[512];
  std::snprintf(line, sizeof line, "%-*s  %-6s %8s  %s\n", static_cast<int>(w), "scenario", "result", "time", "key figures (RMS in count)");
  t << line;
  int passed = 0;
  for (const auto& o : outcomes) {
    passed += o.passed ? 1 : 0;
    std::snprintf(line, sizeof line, "%-*s  %-6s %7.1fs  %s\n", static_cast<int>(w), o.name.c_str(),
                  o.passed ? "PASS" : "FAIL", o.wall_s, o.error.empty() ? o.figures.c_str() : o.error.c_str());
    t << line;
    for (const auto& c : o.checks)
      if (!c.passed) t << std::string(w + 2, ' ') << "  FAILED: " << c.text << "\n";
  }
  t << passed << "/" << outcomes.size() << " scenarios passed in " << fmt("%.1f", total_s) << " s\n";
  return t.str();
}

std::string xml_escape(const std::string& s) {
  std::string o;
  for (unsigned char c : s) {
    switch (c) {
      case '&': o += "&amp;"; break;
      case '<': o += "&lt;"; break;
      case '>': o += "&gt;"; break;
      case '"': o += "&quot;"; break;
      case '\'': o += "&apos;"; break;
      default:
        if (c < 0x20 && c != '\t' && c != '\n' && c != '\r') o += ' ';  // not allowed in XML 1.0
        else o += static_cast<char>(c);
    }
  }
  return o;
}

std::string junit_xml(const std::vector<ScenarioOutcome>& outcomes, const std::string& suite, double total_s) {
  int failures = 0, errors = 0;
  for (const auto& o : outcomes) {
    if (!o.error.empty()) ++errors;
    else if (!o.passed) ++failures;
  }
  std::ostringstream x;
  x << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  x << "<testsuites name=\"" << xml_escape(suite) << "\" tests=\"" << outcomes.size() << "\" failures=\"" << failures
    << "\" errors=\"" << errors << "\" time=\"" << fmt("%.3f", total_s) << "\">\n";
  x << "  <testsuite name=\"" << xml_escape(suite) << "\" tests=\"" << outcomes.size() << "\" failures=\"" << failures
    << "\" errors=\"" << errors << "\" time=\"" << fmt("%.3f", total_s) << "\">\n";
  for (const auto& o : outcomes) {
    x << "    <testcase classname=\"" << xml_escape(suite) << "\" name=\"" << xml_escape(o.name) << "\" file=\""
      << xml_escape(o.file) << "\" time=\"" << fmt("%.3f", o.wall_s) << "\">\n";
    if (!o.error.empty()) x << "      <error message=\"" << xml_escape(o.error) << "\"/>\n";
    for (const auto& c : o.checks)
      if (!c.passed) x << "      <failure message=\"" << xml_escape(c.text) << "\"/>\n";
    std::string out = o.figures + "\n";
    for (const auto& c : o.checks) out += std::string(c.passed ? "[PASS] " : "[FAIL] ") + c.text + "\n";
    if (!o.run_dir.empty()) out += "run folder: " + o.run_dir + "\n";
    x << "      <system-out>" << xml_escape(out) << "</system-out>\n";
    x << "    </testcase>\n";
  }
  x << "  </testsuite>\n</testsuites>\n";
  return x.str();
}

json outcome_to_json(const ScenarioOutcome& o) {
  json checks = json::array();
  for (const auto& c : o.checks) checks.push_back({{"text", c.text}, {"passed", c.passed}});
  return {{"name", o.name}, {"file", o.file}, {"passed", o.passed}, {"error", o.error}, {"checks", checks},
          {"figures", o.figures}, {"wall_s", o.wall_s}, {"run_dir", o.run_dir}};
}

ScenarioOutcome outcome_from_json(const json& j) {
  ScenarioOutcome o;
  o.name = j.at("name").get<std::string>();
  o.file = j.at("file").get<std::string>();
  o.passed = j.at("passed").get<bool>();
  o.error = j.at("error").get<std::string>();
  for (const auto& c : j.at("checks")) o.checks.push_back({c.at("text").get<std::string>(), c.at("passed").get<bool>()});
  o.figures = j.at("figures").get<std::string>();
  o.wall_s = j.at("wall_s").get<double>();
  o.run_dir = j.at("run_dir").get<std::string>();
  return o;
}

namespace {

// ---- the child: one scenario ------------------------------------------------------------

// The regress observer participant: FRF, filter sets, the first unfiltered scan; the rogue.
struct Observer {
  std::atomic<bool> stop{false};
  bool have_frf = false;
  PlantFrf plant;
  ControllerFrf controller;
  std::map<std::uint32_t, net::FilterSetMsg> filters;
  std::vector<double> region_peaks_hz;
  std::string rogue_note;
  std::string error;

  // security: the run's (RunSecurity); the observer holds the designer identity (it reads what a
  // designer reads, and the rogue is a designer identity publishing an unsafe set: the twin's own
  // check, not access control, must stop it).
  void run(int domain, bool rogue, const RunSecurity& security) {
    try {
      net::FastDdsBusOptions bo;
      bo.domain_id = domain;
      bo.run_id = security.run_id;
      if (!security.dir.empty()) bo.security = {security.dir, "designer"};
      bo.participant_name = "regress_observer";
      auto bus = net::make_fastdds_bus(bo);
      auto frf = bus->reader(net::topics::frf);
      auto fin = bus->reader(net::topics::filters);
      auto err = bus->reader(net::topics::errors);
      std::unique_ptr<net::Writer<net::FilterSetMsg>> rogue_out;
      if (rogue) rogue_out = bus->writer(net::topics::filters);
      bool rogue_sent = false;
      net::ScanAssembler assembler;
      while (!stop.load()) {
        bool any = false;
        net::FrequencyResponseMsg fm;
        while (frf->take(fm)) {
          plant = net::plant_from_message(fm);
          controller = net::controller_from_message(fm);
          have_frf = true;
          any = true;
        }
        net::FilterSetMsg f;
        while (fin->take(f)) {
          filters[f.design_id] = f;
          any = true;
        }
        net::ErrorChunkMsg c;
        for (int i = 0; i < 64 && err->take(c); ++i) {
          any = true;
          if (auto s = assembler.add(c); s && s->design_id == 0 && region_peaks_hz.empty()) {
            for (const auto& r : s->record.regions) {
              ScanRecord one;
              one.regions.push_back(r);
              region_peaks_hz.push_back(dominant_frequency_hz(one, 0));
            }
          }
        }
        if (rogue && have_frf && !rogue_sent) {
          // An unstable set from an authenticated designer identity: an x peak at 80 Hz (rho 0.3,
          // eta 0.02, +23.5 dB) above the gain crossover. On this scenario's FRF it clears the
          // gain/phase-margin circle (eq. 20) and the Gershgorin bands (eq. 21) at every point,
          // yet the loop gains two crossovers and two closed-loop poles outside the unit circle;
          // only the twin's stability count (generalized Nyquist, spectral radius) stops it.
          net::FilterSetMsg bad;
          bad.design_id = 900;
          bad.designer = "regress_rogue";
          bad.axes[0].filters.push_back(PeakFilter{2 * M_PI * 80.0, 0.3, 0.02});
          rogue_out->write(bad);
          rogue_out->wait_for_acknowledgments(std::chrono::seconds(5));
          rogue_note = "rogue filter set 900 published: x omega " + fmt("%.2f", 2 * M_PI * 80.0) +
                       " rad/s (80 Hz), rho 0.3, eta 0.02";
          rogue_sent = true;
        }
        if (!any) bus->wait(std::chrono::milliseconds(50));
      }
    } catch (const std::exception& e) {
      error = std::string("regress observer: ") + e.what();
    }
  }
};

// Designer supervisor for `inject: designer_sigkill`: started by the launcher in place of the
// designer (same arguments); SIGKILLs the real designer once it has published a filter set,
// restarts it 2 s later, forwards SIGTERM/SIGINT.
fs::path write_supervisor(const fs::path& run, const std::string& designer_exe) {
  const fs::path p = run / "designer_supervisor.sh";
  const fs::path log = run / "logs" / "designer.log";
  std::ofstream f(p);
  f << "#!/bin/sh\n"
    << "# twin regress: designer killed with SIGKILL after its first filter set, then restarted\n"
    << "DESIGNER='" << designer_exe << "'\nLOG='" << log.string() << "'\n"
    << "child=\n"
    << "trap 'if [ -n \"$child\" ]; then kill -TERM $child 2>/dev/null; wait $child; fi; exit 0' TERM INT\n"
    << "\"$DESIGNER\" \"$@\" & child=$!\n"
    << "while ! grep -q 'published filter set' \"$LOG\" 2>/dev/null; do\n"
    << "  if ! kill -0 $child 2>/dev/null; then wait $child; exit $?; fi\n"
    << "  sleep 0.1\n"
    << "done\n"
    << "kill -KILL $child; wait $child 2>/dev/null\n"
    << "echo \"regress supervisor: designer pid $child killed with SIGKILL after its first filter set\"\n"
    << "child=\n"
    << "sleep 2\n"
    << "\"$DESIGNER\" \"$@\" & child=$!\n"
    << "echo \"regress supervisor: designer restarted (pid $child)\"\n"
    << "while kill -0 $child 2>/dev/null; do wait $child; done\n"
    << "exit 0\n";
  f.close();
  fs::permissions(p, fs::perms::owner_all | fs::perms::group_read | fs::perms::group_exec | fs::perms::others_read |
                         fs::perms::others_exec);
  return p;
}

// Constraint values (normalized g of eqs. 20, 21; <= 0 holds) of the applied set on the twin's FRF,
// with the scenario's design settings (g_m, Phi_m, Gershgorin band): set_constraint_worst.
void constraint_facts(const Observer& ob, const designer::Options& opt, unsigned design, double Ts_s, RunFacts& f) {
  if (!ob.have_frf) return;
  auto it = ob.filters.find(design);
  if (it == ob.filters.end()) return;
  const SetConstraintWorst w = set_constraint_worst(ob.plant, ob.controller, it->second, opt, Ts_s);
  f.circle_worst = w.circle;
  f.gershgorin_worst = w.gershgorin;
}

fs::path golden_path(const std::string& scenario_file) {
  return fs::path(scenario_file).parent_path() / "golden" / (scenario_stem(scenario_file) + ".json");
}

ScenarioOutcome run_child(const std::string& file, int domain, const fs::path& run, LauncherOptions lo,
                          const std::atomic<bool>& stop, bool update_golden) {
  const auto t0 = Clock::now();
  ScenarioOutcome out;
  out.file = file;
  out.name = scenario_stem(file);
  out.run_dir = run.string();
  const ScenarioSpec spec = load_scenario_spec(file);  // validated by the parent already
  const ScenarioExpectations& e = spec.expect;
  fs::create_directories(run / "logs");
  designer::Options dopt;
  if (!spec.design_yaml.empty()) {
    std::ofstream(run / "design.yaml") << spec.design_yaml;
    lo.design_config = (run / "design.yaml").string();
    dopt = designer::load_design_yaml(lo.design_config);
  }
  lo.scenario_file = file;
  lo.scans = e.run.scans;
  lo.after_filter = e.run.after_filter;
  lo.timeout_s = e.run.timeout_s;
  lo.grace_s = 20;
  lo.speed = e.run.speed;
  lo.repeat_disturbance = e.run.repeat_disturbance;
  lo.run_dir = run.string();
  lo.expect.enabled = false;  // the scenario's own expectations are checked below
  if (e.run.inject == Injection::designer_sigkill) lo.designer_exe = write_supervisor(run, lo.designer_exe).string();
  ObservedRun observed;
  try {
    observed = prepare_observed_run(lo, run, domain);  // a free domain from `domain` on, the PKI, the run id
  } catch (const std::exception& ex) {
    out.error = std::string("run setup: ") + ex.what();
    out.wall_s = std::chrono::duration<double>(Clock::now() - t0).count();
    return out;
  }

  Observer ob;
  std::thread obs([&] { ob.run(lo.domain, e.run.inject == Injection::rogue_filter, observed.security); });
  RunFacts f;
  try {
    f.launcher_status = run_twin(lo, &stop);
  } catch (const std::exception& ex) {
    out.error = std::string("launcher: ") + ex.what();
  }
  ob.stop.store(true);
  obs.join();
  {  // why the launcher failed, in its own words, so the suite's line says which process and how
    std::istringstream sum(read_text(run / "summary.txt"));
    for (std::string line; std::getline(sum, line);)
      if (line.rfind("FAILED: ", 0) == 0) f.launcher_failure += (f.launcher_failure.empty() ? "" : "; ") + line.substr(8);
  }
  try {
    const fs::path rp = run / "report" / "report.json";
    if (fs::exists(rp)) facts_from_report(json::parse(read_text(rp)), f);
  } catch (const std::exception& ex) {
    out.error = "cannot read report.json: " + std::string(ex.what());
  }
  facts_from_logs(read_text(run / "logs" / "designer.log"), read_text(run / "logs" / "stage_sim.log"), f);
  f.region_peaks_hz = ob.region_peaks_hz;
  if (f.changed) {
    try {
      constraint_facts(ob, dopt, f.applied_design, stage_sim::load_scenario_file(file).control_period_s(), f);
    } catch (const std::exception& ex) {
      out.error = std::string("constraint check: ") + ex.what();
    }
  }
  if (!ob.error.empty()) out.error = ob.error;
  f.wall_s = std::chrono::duration<double>(Clock::now() - t0).count();
  phase_facts(e, f);  // expect.cascade's per-phase figures (golden)
  out.checks = evaluate(e, f);
  if (!ob.rogue_note.empty()) out.checks.push_back({ob.rogue_note, ob.rogue_note.rfind("rogue filter set", 0) == 0});
  const fs::path gp = golden_path(file);
  if (!update_golden && fs::exists(gp)) {
    try {
      for (auto& c : compare_golden(json::parse(read_text(gp)), f, gp.string())) out.checks.push_back(c);
    } catch (const std::exception& ex) {
      out.checks.push_back({gp.string() + ": cannot read the golden figures: " + ex.what(), false});
    }
  }
  out.figures = key_figures(f);
  out.passed = out.error.empty() && all_passed(out.checks);
  if (update_golden) {
    if (!e.run.repeat_disturbance) {
      out.checks.push_back({"golden figures not written: the scenario's scans have different disturbance realizations "
                            "(run.repeat_disturbance: false), its figures do not repeat",
                            true});
    } else if (!out.passed) {
      out.checks.push_back({"golden figures not written: the run failed", false});
    } else {
      fs::create_directories(gp.parent_path());
      io::write_file_atomically(gp.string(), golden_from_facts(f, out.name).dump(2) + "\n");
      out.checks.push_back({"golden figures written to " + gp.string(), true});
    }
  }
  out.wall_s = f.wall_s;
  return out;
}

// ---- the parent ---------------------------------------------------------------------------

std::string self_exe() {
  std::error_code ec;
  const auto p = fs::read_symlink("/proc/self/exe", ec);
  if (ec) throw std::runtime_error("cannot resolve /proc/self/exe");
  return p.string();
}

// `--child`: one scenario in this process; result.json in out_dir for the parent.
int child_main(const std::string& file, int domain, const std::string& out_dir, const LauncherOptions& lo,
               bool update_golden) {
  net::StopSignalWatcher signals;
  std::atomic<bool> stop{false};
  signals.on_stop([&] { stop.store(true); });
  int rc = 1;
  try {
    const ScenarioOutcome o = run_child(file, domain, out_dir, lo, stop, update_golden);
    std::ofstream(fs::path(out_dir) / "result.json") << outcome_to_json(o).dump(2) << "\n";
    for (const auto& c : o.checks) std::printf("[%s] %s\n", c.passed ? "PASS" : "FAIL", c.text.c_str());
    if (!o.error.empty()) std::printf("ERROR: %s\n", o.error.c_str());
    rc = o.passed ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "twin regress: %s\n", e.what());
  }
  signals.on_stop(nullptr);
  return rc;
}

// The scenario's design: block through the designer's own strict loader (on the block as
// written, in a temporary file); its errors name the scenario file's line of the key.
void validate_design_block(const std::string& file, const ScenarioSpec& s) {
  const fs::path tmp = fs::temp_directory_path() / ("twin_regress_design_" + std::to_string(getpid()) + ".yaml");
  std::ofstream(tmp) << s.design_yaml;
  try {
    designer::load_design_yaml(tmp.string());
  } catch (const std::exception& e) {
    fs::remove(tmp);
    // "TMP:LINE: ... 'key' ..." -> this file's line of that design key.
    std::string msg = e.what();
    if (msg.rfind(tmp.string(), 0) == 0) msg = msg.substr(msg.find(':', tmp.string().size() + 1) + 1);
    while (!msg.empty() && msg.front() == ' ') msg.erase(0, 1);
    int line = s.design_line;
    const auto q1 = msg.find('\''), q2 = q1 == std::string::npos ? q1 : msg.find('\'', q1 + 1);
    if (q2 != std::string::npos)
      for (const auto& kl : s.design_key_lines)
        if (kl.first == msg.substr(q1 + 1, q2 - q1 - 1)) line = kl.second;
    throw std::invalid_argument(file + ":" + std::to_string(line) + ": design: " + msg);
  }
  fs::remove(tmp);
}

// Every file is validated before anything runs (the first error is one line, exit 2).
std::vector<std::string> validated_scenario_files(const std::vector<std::string>& inputs) {
  const std::vector<std::string> files =
      collect_scenario_files(inputs.empty() ? std::vector<std::string>{app::default_scenarios_dir(SCANTWIN_SOURCE_DIR, SCANTWIN_BUILD_TREE)}
                                           : inputs);
  for (const auto& f : files) {
    stage_sim::load_scenario_file(f);
    const ScenarioSpec s = load_scenario_spec(f);
    if (!s.design_yaml.empty()) validate_design_block(f, s);
  }
  return files;
}

struct SuiteRun {
  fs::path root;     // run folders, summary.txt
  std::string self;  // this executable, for the child runs
  LauncherOptions exes;
  int base_domain = 0;  // scenario i runs on DDS domain base_domain + i
  int jobs = 2;
  bool update_golden = false;
};

struct RunningChild {
  std::size_t index;
  pid_t pid;
  Clock::time_point start;
};

// Starts the child run of scenario i; a spawn failure is that scenario's error.
void start_child(const std::vector<std::string>& files, std::size_t i, const SuiteRun& s,
                 std::vector<ScenarioOutcome>& outcomes, std::vector<RunningChild>& running) {
  const fs::path run = s.root / scenario_stem(files[i]);
  fs::remove_all(run);
  fs::create_directories(run);
  const int domain = s.base_domain + static_cast<int>(i);
  std::vector<std::string> args = {s.self, "regress", "--child", fs::absolute(files[i]).string(), "--child-domain",
                                   std::to_string(domain), "--out", run.string(),
                                   "--stage-sim", s.exes.stage_sim_exe, "--designer", s.exes.designer_exe,
                                   "--monitor", s.exes.monitor_exe};
  if (s.update_golden) args.push_back("--update-golden");
  outcomes[i].name = scenario_stem(files[i]);
  outcomes[i].file = files[i];
  outcomes[i].run_dir = run.string();
  try {
    running.push_back({i, spawn_logged(args, run / "regress.log"), Clock::now()});
    std::printf("  started %s (domain %d)\n", outcomes[i].name.c_str(), domain);
  } catch (const std::exception& e) {
    outcomes[i].error = e.what();
  }
  std::fflush(stdout);
}

// The outcome of a child that has exited with waitpid status st: its result.json, or an error.
void collect_child(const RunningChild& r, int st, ScenarioOutcome& o) {
  const double wall = std::chrono::duration<double>(Clock::now() - r.start).count();
  try {
    o = outcome_from_json(json::parse(read_text(fs::path(o.run_dir) / "result.json")));
  } catch (const std::exception&) {
    o.error = "the scenario run ended without a result (" +
              std::string(WIFEXITED(st) ? "exit status " + std::to_string(WEXITSTATUS(st))
                                        : "signal " + std::to_string(WTERMSIG(st))) +
              "); see " + o.run_dir + "/regress.log";
    o.passed = false;
  }
  o.wall_s = wall;
  std::printf("  %s %s (%.1f s)\n", o.passed ? "PASS" : "FAIL", o.name.c_str(), wall);
  std::fflush(stdout);
}

// Runs the scenarios as child processes, s.jobs at a time; on stop, SIGTERMs the running ones
// and starts no more.
std::vector<ScenarioOutcome> run_suite(const std::vector<std::string>& files, const SuiteRun& s,
                                       const std::atomic<bool>& stop) {
  std::vector<ScenarioOutcome> outcomes(files.size());
  std::vector<RunningChild> running;
  std::size_t next = 0;
  std::printf("twin regress: %zu scenarios, %d at a time, DDS domains %d..%zu, runs in %s\n", files.size(), s.jobs,
              s.base_domain, s.base_domain + files.size() - 1, s.root.c_str());
  std::fflush(stdout);
  bool sent_term = false;
  while (next < files.size() || !running.empty()) {
    while (!stop.load() && next < files.size() && static_cast<int>(running.size()) < s.jobs)
      start_child(files, next++, s, outcomes, running);
    if (stop.load() && !sent_term) {
      for (const auto& r : running) kill(r.pid, SIGTERM);
      sent_term = true;
      next = files.size();
    }
    for (std::size_t k = 0; k < running.size();) {
      int st = 0;
      if (waitpid(running[k].pid, &st, WNOHANG) != running[k].pid) {
        ++k;
        continue;
      }
      collect_child(running[k], st, outcomes[running[k].index]);
      running.erase(running.begin() + static_cast<long>(k));
    }
    if (!running.empty()) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  return outcomes;
}

// The table on stdout and in summary.txt, the JUnit XML; 0 when every scenario passed.
int write_suite_results(const std::vector<ScenarioOutcome>& outcomes, double total_s, const fs::path& root,
                        const std::string& junit) {
  bool all = !outcomes.empty();
  for (const auto& o : outcomes) all = all && o.passed;
  const std::string table = format_table(outcomes, total_s);
  std::fputs(table.c_str(), stdout);
  std::ofstream(root / "summary.txt") << table;
  if (!junit.empty()) {
    std::ofstream j(junit);
    j << junit_xml(outcomes, "scantwin.scenarios", total_s);
    if (!j) {
      std::fprintf(stderr, "twin regress: cannot write %s\n", junit.c_str());
      return 1;
    }
  }
  return all ? 0 : 1;
}

}  // namespace

int regress_main(int argc, char** argv, const LauncherOptions& exes) {
  std::vector<std::string> inputs;
  int jobs = 2;
  std::string junit, out_dir, child_file;
  int domain_base = -1, child_domain = -1;
  LauncherOptions lo = exes;
  CLI::App app{"twin regress: run the scenario suite (scenarios/*.yaml with expect: blocks) and compare"};
  app.add_option("SCENARIOS", inputs, "scenario files or directories (default: scenarios)");
  app.add_option("--jobs", jobs, "scenarios run at a time (default 2)")->check(CLI::Range(1, 8));
  app.add_option("--junit", junit, "write JUnit XML here");
  app.add_option("--out", out_dir, "run folders go here (default runs/regress-<UTC time>)");
  app.add_option("--domain-base", domain_base, "DDS domain of the first scenario (default 140 + pid % 40)")
      ->check(CLI::Range(0, 232));
  app.add_option("--stage-sim", lo.stage_sim_exe, "stage_sim executable");
  app.add_option("--designer", lo.designer_exe, "designer executable");
  app.add_option("--monitor", lo.monitor_exe, "monitor executable");
  bool update_golden = false;
  app.add_flag("--update-golden", update_golden,
               "write each passing scenario's key figures to scenarios/golden/<name>.json (only scenarios with "
               "run.repeat_disturbance); without it, existing golden files are compared");
  app.add_option("--child", child_file, "(internal) run one scenario")->group("");
  app.add_option("--child-domain", child_domain, "(internal)")->group("");
  if (const auto rc = cli::parse(app, argc, argv, "twin regress")) return *rc;

  if (!child_file.empty()) return child_main(child_file, child_domain, out_dir, lo, update_golden);

  std::vector<std::string> files;
  try {
    files = validated_scenario_files(inputs);
    lo.scenario_file = files.front();
    lo.validate();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "twin regress: %s\n", e.what());
    return 2;
  }
  SuiteRun suite;
  suite.jobs = jobs;
  suite.base_domain = domain_base >= 0 ? domain_base : 140 + static_cast<int>(getpid() % 40);
  if (suite.base_domain + static_cast<int>(files.size()) - 1 > 232) {
    std::fprintf(stderr, "twin regress: --domain-base %d + %zu scenarios exceeds DDS domain 232\n", suite.base_domain,
                 files.size());
    return 2;
  }
  suite.root = out_dir.empty() ? fs::path("runs") / ("regress-" + utc_stamp()) : fs::path(out_dir);
  fs::create_directories(suite.root);
  suite.self = self_exe();
  suite.exes = lo;
  suite.update_golden = update_golden;

  net::StopSignalWatcher signals;
  std::atomic<bool> stop{false};
  signals.on_stop([&] { stop.store(true); });
  const auto t0 = Clock::now();
  const std::vector<ScenarioOutcome> outcomes = run_suite(files, suite, stop);
  signals.on_stop(nullptr);
  const int rc = write_suite_results(outcomes, std::chrono::duration<double>(Clock::now() - t0).count(), suite.root, junit);
  return stop.load() ? 1 : rc;
}

}  // namespace scantwin::monitor

namespace scantwin::monitor {

SetConstraintWorst set_constraint_worst(const PlantFrf& plant, const ControllerFrf& controller, const net::FilterSetMsg& set,
                                        const designer::Options& opt, double Ts_s) {
  DisturbanceSpectrum flat;  // eq. 19 is not evaluated (alpha = 0): any positive |d|
  flat.freq_hz = plant.freq_hz;
  flat.amplitude.assign(plant.size(), Vec6::Ones());
  SetConstraintWorst out;
  for (int a = 0; a < kNumAxes; ++a) {
    const net::AxisFiltersMsg& axis = set.axes[static_cast<std::size_t>(a)];
    if (axis.filters.empty() && !axis.compensator) continue;
    const twin::FilterChain chain = stage_sim::axis_filter_chain(axis, Ts_s);
    // The grid's omega is the single filter's only (check_loop does not use it): any in the band.
    const double omega = axis.filters.empty() ? 2.0 * M_PI * plant.freq_hz.front() : axis.filters.front().omega_rad_s;
    const designer::DesignGrid g = designer::make_design_grid(plant, controller, flat, a, omega, opt);
    std::vector<cdouble> loop(g.size());
    for (std::size_t k = 0; k < g.size(); ++k) loop[k] = g.L0[k] * twin::filter_chain_frf(chain, g.w_rad_s[k], Ts_s);
    const designer::ConstraintCheck c = designer::check_loop(g, loop, 0.0);
    const double gw = c.gershgorin_21.applies ? c.gershgorin_21.worst : -INFINITY;
    out.circle = std::max(out.circle.value_or(-INFINITY), c.circle_20.worst);
    out.gershgorin = std::max(out.gershgorin.value_or(-INFINITY), gw);
  }
  return out;
}

}  // namespace scantwin::monitor
