// Faults in `twin run` (issue 19): the real processes killed with SIGKILL at the moments that
// matter, and what the launcher makes of it: the child restarted (bounded, reported), the run's data
// kept (the monitor's record, the twin's state), the exit status and the words of summary.txt.
#include <gtest/gtest.h>

#include <dirent.h>
#include <signal.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <thread>

#include <nlohmann/json.hpp>

#include "tests/idl/fastdds/dds_test_util.h"
#include "tests/system/system_util.h"

using namespace scantwin::net::testing;
using namespace std::chrono_literals;
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// The pid of the child of `parent` whose command line contains `word` (an executable path of
// this build), or -1.
pid_t child_of(pid_t parent, const std::string& word) {
  DIR* d = opendir("/proc");
  if (d == nullptr) return -1;
  pid_t found = -1;
  while (dirent* e = readdir(d)) {
    const pid_t pid = static_cast<pid_t>(std::atoi(e->d_name));
    if (pid <= 0) continue;
    std::ifstream st("/proc/" + std::to_string(pid) + "/stat");
    std::string line;
    std::getline(st, line);
    const auto close = line.rfind(')');
    if (close == std::string::npos) continue;
    std::istringstream rest(line.substr(close + 2));
    char state = 0;
    pid_t ppid = 0;
    rest >> state >> ppid;
    if (ppid != parent || state == 'Z') continue;
    const std::string cmd = read_file("/proc/" + std::to_string(pid) + "/cmdline");
    if (cmd.find(word) != std::string::npos) found = pid;
  }
  closedir(d);
  return found;
}

// True while `pid` exists and is not a zombie.
bool alive(pid_t pid) {
  std::ifstream st("/proc/" + std::to_string(pid) + "/stat");
  std::string line;
  if (!std::getline(st, line)) return false;
  const auto close = line.rfind(')');
  return close != std::string::npos && close + 2 < line.size() && line[close + 2] != 'Z';
}

bool contains(const fs::path& file, const std::string& text) { return read_file(file).find(text) != std::string::npos; }

std::size_t count_of(const std::string& hay, const std::string& needle) {
  std::size_t n = 0;
  for (auto p = hay.find(needle); p != std::string::npos; p = hay.find(needle, p + 1)) ++n;
  return n;
}

// Recorded scan lines of the monitor's record so far.
std::size_t recorded_scans(const fs::path& run) {
  return count_of(read_file(run / "report" / "record.jsonl"), "\"type\":\"scan\"");
}

struct TwinRun {
  fs::path dir;
  int domain = 0;
  pid_t pid = -1;
  std::string summary() const { return read_file(dir / "summary.txt"); }
  std::string log() const { return read_file(dir / "twin_run.log"); }
  std::string all() const {
    return log() + "\n--- stage_sim.log\n" + read_file(dir / "logs" / "stage_sim.log") + "\n--- designer.log\n" +
           read_file(dir / "logs" / "designer.log") + "\n--- monitor.log\n" + read_file(dir / "logs" / "monitor.log");
  }
  json report() const { return json::parse(read_file(dir / "report" / "report.json")); }
};

// `twin run` on the short scenario at 4x real time (a scan of 12 s simulated takes ~3 s), so that
// a kill can be placed before or after a given event.
TwinRun start(std::vector<std::string> extra) {
  TwinRun r;
  r.dir = work_dir();
  r.domain = private_domain_id(test_name());
  std::vector<std::string> args = {"--speed", "4", "--run-dir", r.dir.string(), "--no-expectations", "--grace", "20",
                                   "--restart-backoff", "0.5"};
  args.insert(args.end(), extra.begin(), extra.end());
  r.pid = start_twin_run(kShort, args, r.domain, r.dir / "twin_run.log");
  EXPECT_GT(r.pid, 0);
  return r;
}

int finish(TwinRun& r, std::chrono::seconds timeout = 240s) {
  const int rc = wait_exit(r.pid, timeout);
  reap(r.pid);
  return rc;
}

// SIGKILL of the child `exe`, once `ready` holds; returns the pid killed.
pid_t kill_child_when(const TwinRun& r, const std::string& exe, const std::function<bool()>& ready) {
  pid_t victim = -1;
  EXPECT_TRUE(eventually([&] { return ready() && (victim = child_of(r.pid, exe)) > 0; }, 120s, 20ms)) << r.all();
  if (victim > 0) {
    EXPECT_EQ(kill(victim, SIGKILL), 0);
  }
  return victim;
}

}  // namespace

// The designer killed after it received the FRF and before it published a filter: restarted, it gets
// the FRF again (TRANSIENT_LOCAL), designs from a later scan, and the twin applies that filter.
TEST(Supervision, DesignerKilledBeforeItsFilterWasAppliedIsRestartedAndTheRunCompletes) {
  TwinRun r = start({"--scans", "4", "--after-filter", "1"});
  const fs::path dlog = r.dir / "logs" / "designer.log";
  kill_child_when(r, SCANTWIN_DDS_DESIGNER, [&] { return contains(dlog, "received FRF") && !contains(dlog, "published filter set"); });
  ASSERT_FALSE(contains(r.dir / "logs" / "stage_sim.log", "applied filter set")) << "the kill came too late\n" << r.all();
  const int rc = finish(r);
  EXPECT_EQ(rc, 6) << r.all();
  const std::string sum = r.summary();
  EXPECT_NE(sum.find("designer at"), std::string::npos) << sum;
  EXPECT_NE(sum.find("killed by signal Killed; restarting it"), std::string::npos) << sum;
  EXPECT_NE(sum.find("RECOVERED"), std::string::npos) << sum;
  EXPECT_EQ(sum.find("FAILED"), std::string::npos) << sum;
  // The restarted designer received the FRF and its filter ran.
  EXPECT_EQ(count_of(read_file(dlog), "received FRF"), 2u) << read_file(dlog);
  const json rep = r.report();
  ASSERT_EQ(rep["changes"].size(), 1u) << rep.dump(1);
  EXPECT_EQ(rep["changes"][0]["from_design"], 0);
  EXPECT_EQ(rep["stream"]["sequence_gaps"], 0);
}

// The designer killed after the twin applied its filter: the twin keeps scanning with it; the
// restarted designer learns the running set from the latched filter topic, adopts it and does not
// publish another.
TEST(Supervision, DesignerKilledAfterItsFilterWasAppliedIsRestartedAndAdoptsTheRunningSet) {
  TwinRun r = start({"--scans", "5", "--after-filter", "3"});
  const fs::path tlog = r.dir / "logs" / "stage_sim.log";
  kill_child_when(r, SCANTWIN_DDS_DESIGNER, [&] { return contains(tlog, "applied filter set"); });
  const int rc = finish(r);
  EXPECT_EQ(rc, 6) << r.all();
  EXPECT_NE(r.summary().find("RECOVERED"), std::string::npos) << r.summary();
  const std::string dlog = read_file(r.dir / "logs" / "designer.log");
  EXPECT_NE(dlog.find("adopted the running filter set"), std::string::npos) << dlog;
  const json rep = r.report();
  EXPECT_EQ(rep["filters"].size(), 1u) << rep["filters"].dump(1);
  // No scan ran without the filter after it was applied: the twin did not wait for the designer.
  bool filtered = false;
  for (const auto& s : rep["scans"]) {
    if (s["design_id"] != 0) filtered = true;
    if (filtered) {
      EXPECT_NE(s["design_id"], 0) << rep["scans"].dump(1);
    }
  }
  EXPECT_EQ(rep["lost_scans"].size(), 0u);
}

// The monitor killed after it recorded a scan: its record survives, the restarted monitor
// continues the same record (--resume) and catches up the FRF and the running filter set from
// TRANSIENT_LOCAL; the scans it missed are marked lost in the report.
TEST(Supervision, MonitorKilledKeepsItsRecordAndTheRestartedMonitorContinuesIt) {
  TwinRun r = start({"--scans", "5", "--after-filter", "2"});
  kill_child_when(r, SCANTWIN_DDS_MONITOR, [&] { return recorded_scans(r.dir) >= 1; });
  // What it had recorded is on disk, whole lines only, before any restart could add to it.
  const std::size_t kept = recorded_scans(r.dir);
  EXPECT_GE(kept, 1u);
  const int rc = finish(r);
  EXPECT_EQ(rc, 6) << r.all();
  const std::string sum = r.summary();
  EXPECT_NE(sum.find("monitor at"), std::string::npos) << sum;
  const json rep = r.report();
  EXPECT_EQ(rep["monitor_starts"], 2);
  ASSERT_GE(rep["scans"].size(), 5u) << rep["scans"].dump(1);
  EXPECT_EQ(rep["scans"][0]["scan_id"], 1) << "the first life's scans are kept";
  std::set<unsigned> ids;
  for (const auto& s : rep["scans"]) EXPECT_TRUE(ids.insert(s["scan_id"].get<unsigned>()).second) << "scan recorded twice";
  // Every scan between the first and the last is either recorded or listed as lost.
  const unsigned last = *ids.rbegin();
  EXPECT_EQ(ids.size() + rep["lost_scans"].size(), last) << rep.dump(1);
  EXPECT_EQ(rep["complete"], rep["lost_scans"].empty());
  if (!rep["lost_scans"].empty()) {
    EXPECT_NE(sum.find("INCOMPLETE"), std::string::npos) << sum;
  }
  EXPECT_EQ(rep["changes"].size(), 1u);
  EXPECT_TRUE(fs::is_regular_file(r.dir / "report.html")) << sum;
}

// stage_sim killed while it scans with the applied filter: restarted, it resumes from its state
// file with that filter set (checked again on its own FRF), continues the scan numbering after the
// interrupted scan, which the report marks as lost.
TEST(Supervision, StageSimKilledResumesWithTheFilterSetItHadAccepted) {
  TwinRun r = start({"--scans", "6", "--after-filter", "3"});
  const fs::path tlog = r.dir / "logs" / "stage_sim.log";
  // Scan 3 done with the filter, then 1 s into scan 4 (3 s of wall time at 4x): killed mid-scan.
  pid_t victim = -1;
  ASSERT_TRUE(eventually([&] {
    const std::string t = read_file(tlog);
    return t.find("scan 3 done (design ") != std::string::npos && t.find("applied filter set") != std::string::npos &&
           (victim = child_of(r.pid, SCANTWIN_DDS_STAGE_SIM)) > 0;
  }, 120s, 20ms)) << r.all();
  std::this_thread::sleep_for(1s);
  ASSERT_EQ(kill(victim, SIGKILL), 0);
  const json state = json::parse(read_file(r.dir / "state" / "stage_sim.json"));
  const unsigned active = state["active"]["design_id"].get<unsigned>();
  ASSERT_NE(active, 0u) << state.dump(1);
  const int rc = finish(r);
  EXPECT_EQ(rc, 6) << r.all();
  const std::string t = read_file(tlog);
  EXPECT_NE(t.find("resumed from the state file"), std::string::npos) << t;
  const json rep = r.report();
  // Every scan after the restart ran with the set accepted before it.
  bool after_restart = false;
  unsigned prev = 0;
  for (const auto& s : rep["scans"]) {
    const unsigned id = s["scan_id"].get<unsigned>();
    if (prev != 0 && id > prev + 1) after_restart = true;
    if (after_restart) {
      EXPECT_EQ(s["design_id"].get<unsigned>(), active) << rep["scans"].dump(1);
    }
    prev = id;
  }
  EXPECT_EQ(rep["filters"].size(), 1u);
  EXPECT_GE(rep["stream"]["writer_restarts"].get<unsigned>(), 1u);
  EXPECT_NE(t.find("scan 4 was interrupted and is lost; continuing with scan 5 with filter set"), std::string::npos) << t;
  EXPECT_EQ(rep["lost_scans"], json::array({4})) << rep.dump(1);
  EXPECT_FALSE(rep["complete"].get<bool>());
  EXPECT_NE(r.summary().find("INCOMPLETE: scan(s) 4 missing from the record"), std::string::npos) << r.summary();
}

// With no restarts allowed, a killed designer ends the run: exit 5 and the words say which process
// ended how, and how far the run had got (not "before the scans were complete" when they were).
TEST(Supervision, WithoutRestartsAKilledDesignerEndsTheRunWithStatus5) {
  TwinRun r = start({"--scans", "4", "--after-filter", "1", "--max-restarts", "0"});
  kill_child_when(r, SCANTWIN_DDS_DESIGNER, [&] { return recorded_scans(r.dir) >= 1; });
  const int rc = finish(r);
  EXPECT_EQ(rc, 5) << r.all();
  const std::string sum = r.summary();
  EXPECT_NE(sum.find("FAILED: designer killed by signal Killed (0 restarts used)"), std::string::npos) << sum;
  EXPECT_NE(sum.find("of 4 scans recorded"), std::string::npos) << sum;
  EXPECT_TRUE(fs::is_regular_file(r.dir / "report" / "report.json")) << "the run ends with a report of what it has";
}

// SIGKILL of the launcher: every child dies with it (parent-death signal), the monitor still writes
// its report (it gets SIGTERM), nothing is left running.
TEST(Supervision, LauncherKilledLeavesNoOrphans) {
  TwinRun r = start({"--scans", "20", "--after-filter", "1"});
  pid_t kids[3] = {-1, -1, -1};
  const char* exes[3] = {SCANTWIN_DDS_MONITOR, SCANTWIN_DDS_DESIGNER, SCANTWIN_DDS_STAGE_SIM};
  ASSERT_TRUE(eventually(
      [&] {
        for (int i = 0; i < 3; ++i) kids[i] = child_of(r.pid, exes[i]);
        return kids[0] > 0 && kids[1] > 0 && kids[2] > 0 && recorded_scans(r.dir) >= 1;
      },
      120s, 50ms))
      << r.all();
  ASSERT_EQ(kill(r.pid, SIGKILL), 0);
  EXPECT_EQ(wait_exit(r.pid, 10s), 128 + SIGKILL);
  for (int i = 0; i < 3; ++i)
    EXPECT_TRUE(eventually([&] { return !alive(kids[i]); }, 30s, 50ms)) << exes[i] << " (pid " << kids[i] << ") still runs";
  for (pid_t k : kids)
    if (alive(k)) kill(k, SIGKILL);
  EXPECT_TRUE(fs::is_regular_file(r.dir / "report" / "report.json")) << r.all();
  EXPECT_GE(recorded_scans(r.dir), 1u);
}

// Probation (issue 19): a filter safe by the margins but harmful to another axis. The designer's x
// filter passes the twin's check; with the strict probation of probation_scenario.yaml the twin
// sees ty rise on the first scan with it, reverts to no filter and says why; the designer learns
// of it and does not publish the same filter again.
TEST(Probation, AFilterThatHarmsAnotherAxisIsRevertedAndNotRepublished) {
  TwinRun r;
  r.dir = work_dir();
  r.domain = private_domain_id(test_name());
  r.pid = start_twin_run(std::string(SCANTWIN_TEST_DATA) + "/dds/probation_scenario.yaml",
                         {"--scans", "5", "--after-filter", "1", "--repeat-disturbance", "--run-dir", r.dir.string(),
                          "--no-expectations", "--grace", "20"},
                         r.domain, r.dir / "twin_run.log");
  ASSERT_GT(r.pid, 0);
  const int rc = finish(r);
  EXPECT_EQ(rc, 0) << r.all();
  const json rep = r.report();
  ASSERT_EQ(rep["reverted"].size(), 1u) << r.all();
  const std::string why = rep["reverted"][0]["text"].get<std::string>();
  EXPECT_NE(why.find("RMS ty rose"), std::string::npos) << why;
  EXPECT_NE(why.find("back to no filter"), std::string::npos) << why;
  const unsigned bad = rep["reverted"][0]["design_id"].get<unsigned>();
  // Exactly one scan ran with it; every later scan without a filter; the set was published once.
  unsigned with = 0;
  bool seen = false;
  for (const auto& s : rep["scans"]) {
    if (s["design_id"].get<unsigned>() == bad) {
      ++with;
      seen = true;
    } else if (seen) {
      EXPECT_EQ(s["design_id"], 0) << rep["scans"].dump(1);
    }
  }
  EXPECT_EQ(with, 1u) << rep["scans"].dump(1);
  ASSERT_GE(rep["scans"].size(), 5u);
  EXPECT_EQ(rep["filters"].size(), 1u) << rep["filters"].dump(1);
  EXPECT_NE(r.summary().find("Reverted after probation (stage_sim):\n  reverted filter set"), std::string::npos) << r.summary();
  const std::string dlog = read_file(r.dir / "logs" / "designer.log");
  EXPECT_NE(dlog.find("learned that 'stage_sim' reverted filter set " + std::to_string(bad)), std::string::npos) << dlog;
}
