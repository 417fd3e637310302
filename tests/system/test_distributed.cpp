// The distributed twin as its users run it: real processes (stage_sim serve, designer serve,
// monitor, twin run) on a private DDS domain with the shipped Fast DDS profile.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include <nlohmann/json.hpp>

#include "idl/fastdds/fastdds_bus.h"
#include "idl/scan_assembler.h"
#include "tests/idl/fastdds/dds_test_util.h"
#include "tests/system/system_util.h"
#include "tests/support/render_check.h"
#include "twin/io/data_files.h"
#include "twin/scenario.h"

using namespace scantwin;
using namespace scantwin::net;
using namespace scantwin::net::testing;
using namespace std::chrono_literals;
namespace fs = std::filesystem;

namespace {

// The tests that start the processes themselves put their own observer participant on the domain
// (reading status and errors, writing rogue sets): they run with the explicit opt-out --insecure.
// `twin run` below is secure by default; the secure run under attack is tests/monitor/launcher.
std::unique_ptr<Bus> observer_bus(int domain) {
  FastDdsBusOptions o;
  o.domain_id = domain;
  o.participant_name = "test_observer";
  return make_fastdds_bus(o);
}

// Collects status messages; waits for one matching `pred`.
struct StatusLog {
  std::unique_ptr<Reader<StatusMsg>> reader;
  std::vector<StatusMsg> all;
  void drain() {
    StatusMsg s;
    while (reader->take(s))
      if (s.event != StatusEvent::heartbeat) all.push_back(s);
  }
  bool wait_for(Bus& bus, const std::function<bool(const StatusMsg&)>& pred, std::chrono::seconds timeout,
                std::size_t from = 0) {
    const auto end = std::chrono::steady_clock::now() + timeout;
    for (;;) {
      drain();
      for (std::size_t i = from; i < all.size(); ++i)
        if (pred(all[i])) return true;
      if (std::chrono::steady_clock::now() > end) return false;
      bus.wait(100ms);
    }
  }
  std::string dump() const {
    std::string s;
    for (const auto& m : all) s += "  [" + m.process + "] " + to_string(m.event) + ": " + m.text + "\n";
    return s;
  }
};

bool from(const StatusMsg& s, const char* process, StatusEvent e) { return s.process == process && s.event == e; }
bool says(const StatusMsg& s, const char* process, const std::string& text) {
  return s.process == process && s.text.find(text) != std::string::npos;
}

// "scan N done (design D ...): RMS x X y Y ..." lines of the twin's log -> (N, D, x RMS).
std::vector<std::tuple<unsigned, unsigned, double>> twin_scan_lines(const std::string& log) {
  std::vector<std::tuple<unsigned, unsigned, double>> out;
  const std::regex re(R"(scan (\d+) done \(design (\d+),.*RMS x ([0-9.]+))");
  for (std::sregex_iterator it(log.begin(), log.end(), re), end; it != end; ++it)
    out.emplace_back(std::stoul((*it)[1]), std::stoul((*it)[2]), std::stod((*it)[3]));
  return out;
}

// `twin run SCENARIO ARGS...` with this build's executables on `domain`, its output in LOG;
// its exit status (-1: not started, or still running after `timeout`).
int twin_run(const std::string& scenario, std::vector<std::string> args, int domain, const fs::path& log,
             std::chrono::seconds timeout) {
  const pid_t p = start_twin_run(scenario, std::move(args), domain, log);
  if (p <= 0) {
    ADD_FAILURE() << "twin run did not start";
    return -1;
  }
  const int rc = wait_exit(p, timeout);
  reap(p);
  return rc;
}

}  // namespace

// The whole loop through the launcher on a short scenario. The monitor's RMS, computed from
// the chunks received over DDS, is compared with the RMS the twin computed itself.
TEST(DistributedTwin, FullLoopEndToEndOnAShortScenario) {
  const fs::path run = work_dir();
  const int domain = private_domain_id(test_name());
  const int rc = twin_run(kShort, {"--scans", "4", "--after-filter", "2", "--run-dir", run.string(), "--no-expectations",
                                   "--grace", "20"},
                          domain, run / "twin_run.log", 240s);
  ASSERT_EQ(rc, 0) << read_file(run / "twin_run.log");
  const auto report = nlohmann::json::parse(read_file(run / "report" / "report.json"));
  ASSERT_GE(report["scans"].size(), 4u);
  EXPECT_EQ(report["stream"]["sequence_gaps"], 0);
  EXPECT_EQ(report["stream"]["reader_lost_samples"], 0);
  ASSERT_EQ(report["filters"].size(), 1u);
  const auto& f = report["filters"][0];
  EXPECT_EQ(f["designer"], "designer");
  ASSERT_EQ(f["axes"]["x"]["filters"].size(), 1u);
  for (const char* a : {"y", "tz", "z", "tx", "ty"}) EXPECT_TRUE(f["axes"][a]["filters"].empty()) << a;
  ASSERT_EQ(report["changes"].size(), 1u);
  const auto& ch = report["changes"][0];
  EXPECT_EQ(ch["from_design"], 0);
  EXPECT_EQ(ch["to_design"], f["design_id"]);
  // The filter sits on the dominant x error frequency (the monitor's own DTFT of the data) of the
  // scan it was designed from (6.54 or 7.5 Hz: which x line leads depends on the scan).
  const double f_filter = f["axes"]["x"]["filters"][0]["omega_rad_s"].get<double>() / (2 * M_PI);
  double f_dominant = 0.0;
  for (const auto& s : report["scans"])
    if (s["scan_id"] == f["based_on_scan"]) f_dominant = s.value("dominant_x_hz", 0.0);
  ASSERT_GT(f_dominant, 0.0) << "scan " << f["based_on_scan"] << ", which the design names, is not in the report";
  EXPECT_NEAR(f_filter, f_dominant, 0.05 * f_filter);
  EXPECT_LT(ch["rms_after"]["x"].get<double>(), 0.85 * ch["rms_before"]["x"].get<double>());
  // Same numbers on both ends of the wire, scan by scan (the twin prints 3 decimals).
  const auto lines = twin_scan_lines(read_file(run / "logs" / "stage_sim.log"));
  ASSERT_GE(lines.size(), report["scans"].size());
  for (const auto& s : report["scans"]) {
    const unsigned id = s["scan_id"];
    ASSERT_LE(id, lines.size());
    EXPECT_EQ(std::get<0>(lines[id - 1]), id);
    EXPECT_EQ(std::get<1>(lines[id - 1]), s["design_id"].get<unsigned>()) << "scan " << id;
    EXPECT_NEAR(std::get<2>(lines[id - 1]), s["rms"]["x"].get<double>(), 6e-4) << "scan " << id;
  }
  // The data behind the run's report, as received over DDS: errors_before/after.csv are the last
  // unfiltered scan and the first scan with the filter; their x RMS (recomputed here from the CSV)
  // is the twin's own figure for those scans.
  for (const char* name : {"errors_before.csv", "errors_after.csv"}) {
    io::Metadata meta;
    const ScanRecord rec = io::read_errors_csv((run / "report" / name).string(), &meta);
    unsigned scan_id = 0, design_id = 99;
    for (const auto& [k, v] : meta) {
      if (k == "scan_id") scan_id = std::stoul(v);
      if (k == "design_id") design_id = std::stoul(v);
    }
    ASSERT_GE(scan_id, 1u) << name;
    ASSERT_LE(scan_id, lines.size()) << name;
    EXPECT_EQ(design_id, std::get<1>(lines[scan_id - 1])) << name;
    EXPECT_EQ(design_id == 0, std::string(name) == "errors_before.csv") << name;
    double ss = 0.0, n = 0.0;
    for (const auto& r : rec.regions) {
      ss += r.error.row(0).squaredNorm();
      n += static_cast<double>(r.error.cols());
    }
    EXPECT_NEAR(std::sqrt(ss / n), std::get<2>(lines[scan_id - 1]), 6e-4) << name;
  }
  const io::FilterResultFile applied = io::read_filter_json((run / "report" / "filter.json").string());
  EXPECT_TRUE(applied.feasible);
  EXPECT_EQ(applied.axis, "x");
  EXPECT_DOUBLE_EQ(applied.filter.omega_rad_s, f["axes"]["x"]["filters"][0]["omega_rad_s"].get<double>());
  // The run's HTML page: the paper's five figures plus the Bode plot of the x filter (issue 20), each
  // drawn, "after" measured.
  const std::string html = read_file(run / "report.html");
  const auto census = scantwin::report::figure_census(html);
  const std::vector<std::string> ids = {"fig-sensitivity", "fig-nyquist", "fig-bode-x", "fig-error-time", "fig-spectrum",
                                        "fig-rms"};
  ASSERT_EQ(census.size(), ids.size()) << "figures in report.html";
  for (std::size_t i = 0; i < ids.size(); ++i) {
    EXPECT_EQ(census[i].id, ids[i]);
    EXPECT_GT(census[i].paths + census[i].bars, 0) << census[i].id;
  }
  EXPECT_NE(html.find("after, measured"), std::string::npos);
  // Every process stopped cleanly on SIGTERM.
  const std::string summary = read_file(run / "summary.txt");
  EXPECT_NE(summary.find("stage_sim: exited with status 0"), std::string::npos) << summary;
  EXPECT_NE(summary.find("designer: exited with status 0"), std::string::npos) << summary;
  EXPECT_NE(summary.find("monitor: exited with status 0"), std::string::npos) << summary;
}

// Issue 4 acceptance on the default (paper-like) scenario, checked by `twin run` itself: filter
// near the dominant x error frequency, x RMS >= 15 % lower, within 10 % of eq. 29.
TEST(DistributedTwin, DefaultScenarioMeetsTheAcceptanceOfIssue4) {
  const fs::path run = work_dir();
  // Only the required keys: everything else is twin::default_scenario() (stage_sim/scenario/scenario_yaml.h).
  const fs::path scenario = run / "default_scenario.yaml";
  const twin::Scenario def = twin::default_scenario();
  std::ofstream(scenario) << "name: " << def.name << "\nseed: " << def.seed << "\ncontrol_rate_hz: " << def.control_rate_hz
                          << "\n";
  const int domain = private_domain_id(test_name());
  const int rc = twin_run(scenario.string(), {"--scans", "3", "--after-filter", "1", "--run-dir", (run / "run").string(),
                                             "--grace", "30"},
                          domain, run / "twin_run.log", 280s);
  const std::string out = read_file(run / "twin_run.log");
  std::printf("%s", out.c_str());
  EXPECT_EQ(rc, 0) << out;
  EXPECT_EQ(out.find("[FAIL]"), std::string::npos);
  EXPECT_NE(out.find("[PASS] x RMS after within 10 %"), std::string::npos);
  // The run page checks the designer's filter on the scan it was designed from (issue 19: it said
  // "direct check eqs. 19-22: VIOLATED" when it checked it on the last unfiltered scan instead).
  const std::string html = read_file(run / "run" / "report.html");
  EXPECT_NE(html.find("the scan the filter was designed from;"), std::string::npos);
  EXPECT_EQ(html.find("VIOLATED"), std::string::npos);
  EXPECT_TRUE(fs::is_regular_file(run / "run" / "report" / "errors_designed.csv"));
}

// A designer started after the twin published its FRF gets it (TRANSIENT_LOCAL); killed with
// SIGKILL and restarted, it recovers, while the twin keeps scanning with the last accepted filter.
TEST(DistributedTwin, LateDesignerGetsTheFrfAndAKilledDesignerRecovers) {
  const fs::path run = work_dir();
  const int domain = private_domain_id(test_name());
  auto bus = observer_bus(domain);
  StatusLog st{bus->reader(topics::status), {}};
  const pid_t twin_pid = spawn_logged({SCANTWIN_DDS_STAGE_SIM, "serve", "--scenario", kShort, "--insecure", "--domain",
                                       std::to_string(domain), "--speed", "4"},
                                      (run / "stage_sim.log").string());
  ASSERT_GT(twin_pid, 0);
  ASSERT_TRUE(st.wait_for(*bus, [](const StatusMsg& s) { return says(s, "stage_sim", "published FRF 1"); }, 60s))
      << st.dump();
  const std::vector<std::string> des = {SCANTWIN_DDS_DESIGNER, "serve", "--insecure", "--domain", std::to_string(domain)};
  pid_t designer = spawn_logged(des, (run / "designer.log").string());
  ASSERT_GT(designer, 0);
  EXPECT_TRUE(st.wait_for(*bus, [](const StatusMsg& s) { return says(s, "designer", "received FRF 1"); }, 30s))
      << st.dump();
  ASSERT_TRUE(st.wait_for(*bus, [](const StatusMsg& s) { return from(s, "stage_sim", StatusEvent::filter_applied); }, 120s))
      << st.dump();
  const std::uint32_t design = [&] {
    for (const auto& s : st.all)
      if (from(s, "stage_sim", StatusEvent::filter_applied)) return s.design_id;
    return 0u;
  }();
  EXPECT_EQ(design, 1u);

  // Waits for `n` scans done after status line `mark`, each with filter set `design` active.
  // (wait_for applies its predicate to every line from `mark` on each poll: the scans are
  // counted over the log, not per call, so a line polled twice counts once.)
  const auto scans_with_design = [&](int n, std::size_t mark) {
    const auto scans_done = [&] {
      int scans = 0;
      for (std::size_t i = mark; i < st.all.size(); ++i) scans += from(st.all[i], "stage_sim", StatusEvent::scan_done);
      return scans;
    };
    const bool done = st.wait_for(*bus, [&](const StatusMsg&) { return scans_done() >= n; }, 120s, mark);
    for (std::size_t i = mark; i < st.all.size(); ++i) {
      if (from(st.all[i], "stage_sim", StatusEvent::scan_done)) {
        EXPECT_EQ(st.all[i].design_id, design) << st.all[i].text;
      }
    }
    return done;
  };

  ASSERT_EQ(kill(designer, SIGKILL), 0);
  EXPECT_EQ(wait_exit(designer, 10s), 128 + SIGKILL);
  // The twin keeps scanning with filter set 1: two more scans, both with design 1.
  std::size_t mark = st.all.size();
  ASSERT_TRUE(scans_with_design(2, mark)) << st.dump();

  // Restarted: it gets the FRF again and learns the last design id from the filter topic.
  mark = st.all.size();
  designer = spawn_logged(des, (run / "designer.log").string());
  ASSERT_GT(designer, 0);
  EXPECT_TRUE(st.wait_for(*bus, [](const StatusMsg& s) { return says(s, "designer", "received FRF 1"); }, 30s, mark))
      << st.dump();
  mark = st.all.size();
  EXPECT_TRUE(scans_with_design(1, mark)) << st.dump();
  for (const auto& s : st.all) EXPECT_NE(s.event, StatusEvent::filter_rejected) << s.text;

  ASSERT_EQ(kill(designer, SIGTERM), 0);
  ASSERT_EQ(kill(twin_pid, SIGTERM), 0);
  EXPECT_EQ(wait_exit(designer, 30s), 0);
  EXPECT_EQ(wait_exit(twin_pid, 60s), 0) << read_file(run / "stage_sim.log");
  reap(designer);
  reap(twin_pid);
  remove_stale_fastdds_segments();
}

// Another process publishes a NaN, an unstable and a margin-violating filter set: the twin
// rejects each and says why; its loop does not change (with the repeated disturbance, every
// scan's error record is identical to the first one).
TEST(DistributedTwin, RogueFilterSetsAreRejectedWithReasonsAndTheLoopIsUnchanged) {
  const fs::path run = work_dir();
  const int domain = private_domain_id(test_name());
  auto bus = observer_bus(domain);
  StatusLog st{bus->reader(topics::status), {}};
  auto frf = bus->reader(topics::frf);
  auto errors = bus->reader(topics::errors);
  auto rogue = bus->writer(topics::filters);
  const pid_t twin_pid = spawn_logged({SCANTWIN_DDS_STAGE_SIM, "serve", "--scenario", kShort, "--insecure", "--domain",
                                       std::to_string(domain), "--speed", "max", "--repeat-disturbance",
                                       "--wait-readers", "1"},
                                      (run / "stage_sim.log").string());
  ASSERT_GT(twin_pid, 0);
  FrequencyResponseMsg fm;
  ASSERT_TRUE(eventually([&] { return frf->take(fm); }, 60s));
  const PlantFrf plant = plant_from_message(fm);
  const ControllerFrf ctrl = controller_from_message(fm);
  // f_c of x from the received FRF; a wide peak an octave below it erodes the phase margin: at
  // +20 dB (eta 0.1) to below 0 (the loop is unstable, two closed-loop poles outside), at +10 dB
  // (eta 0.3) into the margin circle (eq. 20) only.
  double fc = 0.0;
  for (std::size_t k = 0; k + 1 < plant.size() && fc == 0.0; ++k)
    if (std::abs(plant.P[k](0, 0) * ctrl.C[k](0)) >= 1.0 && std::abs(plant.P[k + 1](0, 0) * ctrl.C[k + 1](0)) < 1.0)
      fc = plant.freq_hz[k];
  ASSERT_GT(fc, 0.0);
  struct Bad {
    std::uint32_t id;
    PeakFilter p;
    const char* why;
  } bad[] = {{11, {41.1, std::nan(""), 0.01}, "non-finite"},
             {12, {41.1, 0.02, -0.005}, "unstable"},
             {13, {2 * M_PI * fc / 2, 1.0, 0.1}, "winds -2 times around the origin"},
             {14, {2 * M_PI * fc / 2, 1.0, 0.3}, "margin circle"}};
  for (const auto& b : bad) {
    FilterSetMsg f;
    f.design_id = b.id;
    f.designer = "rogue";
    f.axes[0].filters.push_back(b.p);
    rogue->write(f);
    // KEEP_LAST 1: let each one arrive before the next replaces it.
    ASSERT_TRUE(rogue->wait_for_acknowledgments(10s));
  }
  for (const auto& b : bad)
    EXPECT_TRUE(st.wait_for(
        *bus,
        [&](const StatusMsg& s) {
          return from(s, "stage_sim", StatusEvent::filter_rejected) && s.design_id == b.id &&
                 s.text.find(b.why) != std::string::npos;
        },
        60s))
        << "set " << b.id << " (" << b.why << ")\n"
        << st.dump();
  // Four scans after the rejections: all without filter, identical to scan 1, sample for sample.
  ScanAssembler asm_;
  std::vector<CompletedScan> scans;
  ErrorChunkMsg c;
  const auto end = std::chrono::steady_clock::now() + 120s;
  std::uint32_t last_rejection_scan = 0;
  while (std::chrono::steady_clock::now() < end) {
    st.drain();
    bool all_rejected = true;
    for (const auto& b : bad) {
      bool seen = false;
      for (const auto& s : st.all) seen = seen || (from(s, "stage_sim", StatusEvent::filter_rejected) && s.design_id == b.id);
      all_rejected = all_rejected && seen;
    }
    if (all_rejected && last_rejection_scan == 0) last_rejection_scan = scans.empty() ? 1 : scans.back().scan_id + 1;
    if (last_rejection_scan != 0 && !scans.empty() && scans.back().scan_id >= last_rejection_scan + 3) break;
    if (errors->take(c)) {
      if (auto s = asm_.add(c)) scans.push_back(std::move(*s));
    } else {
      bus->wait(50ms);
    }
  }
  ASSERT_GE(scans.size(), 4u);
  EXPECT_EQ(asm_.sequence_gaps(), 0u);
  for (const auto& s : scans) {
    EXPECT_EQ(s.design_id, 0u) << "scan " << s.scan_id;
    ASSERT_EQ(s.record.regions.size(), scans[0].record.regions.size());
    for (std::size_t r = 0; r < s.record.regions.size(); ++r)
      EXPECT_EQ(s.record.regions[r].error, scans[0].record.regions[r].error) << "scan " << s.scan_id << " region " << r + 1;
  }
  for (const auto& s : st.all) {
    EXPECT_NE(s.event, StatusEvent::filter_applied) << s.text;
    EXPECT_NE(s.event, StatusEvent::filter_accepted) << s.text;
  }
  ASSERT_EQ(kill(twin_pid, SIGTERM), 0);
  EXPECT_EQ(wait_exit(twin_pid, 60s), 0);
  reap(twin_pid);
}

// The twin at full speed over many scans: every chunk arrives, in order, and the count matches.
TEST(DistributedTwin, NoLostErrorChunksOverALongRunAtFullSpeed) {
  const fs::path run = work_dir();
  const int domain = private_domain_id(test_name());
  auto bus = observer_bus(domain);
  auto errors = bus->reader(topics::errors);
  const int scans = 25;
  const pid_t twin_pid = spawn_logged({SCANTWIN_DDS_STAGE_SIM, "serve", "--scenario", kShort, "--insecure", "--domain",
                                       std::to_string(domain), "--speed", "max", "--scans", std::to_string(scans),
                                       "--wait-readers", "1", "--chunk-samples", "500"},
                                      (run / "stage_sim.log").string());
  ASSERT_GT(twin_pid, 0);
  ScanAssembler asm_;
  std::uint64_t next = 0, gaps = 0, samples = 0;
  ErrorChunkMsg c;
  const auto end = std::chrono::steady_clock::now() + 200s;
  while (asm_.completed_scans() < static_cast<std::uint64_t>(scans) && std::chrono::steady_clock::now() < end) {
    if (!errors->take(c)) {
      bus->wait(50ms);
      continue;
    }
    if (c.sequence_number != next) ++gaps;
    next = c.sequence_number + 1;
    samples += c.num_samples();
    asm_.add(c);
  }
  EXPECT_EQ(wait_exit(twin_pid, 60s), 0) << read_file(run / "stage_sim.log");
  reap(twin_pid);
  EXPECT_EQ(asm_.completed_scans(), static_cast<std::uint64_t>(scans));
  EXPECT_EQ(gaps, 0u);
  EXPECT_EQ(asm_.dropped_scans(), 0u);
  EXPECT_EQ(errors->lost_samples(), 0u);
  // 4 regions x 3 s x 2 kHz per scan.
  EXPECT_EQ(samples, static_cast<std::uint64_t>(scans) * 4u * 6000u);
  std::printf("[ info ] %llu chunks, %llu samples, 0 gaps\n", static_cast<unsigned long long>(next),
              static_cast<unsigned long long>(samples));
}

// `designer request` over Fast DDS with nobody listening: one clear line, exit 4, no hang.
TEST(DistributedTwin, DesignRequestWithoutADesignerExitsWithStatus4) {
  const fs::path run = work_dir();
  const int domain = private_domain_id(test_name());
  const pid_t p = spawn_logged({SCANTWIN_DDS_DESIGNER, "request", "--insecure", "--domain", std::to_string(domain), "--timeout", "2",
                                "--reason", "test"},
                               (run / "request.log").string());
  ASSERT_GT(p, 0);
  const int rc = wait_exit(p, 60s);
  reap(p);
  const std::string out = read_file(run / "request.log");
  EXPECT_EQ(rc, 4) << out;
  EXPECT_NE(out.find("no designer subscribed to the design requests"), std::string::npos) << out;
  const pid_t q = spawn_logged({SCANTWIN_DDS_DESIGNER, "request", "--insecure", "--domain", std::to_string(domain), "--axis", "w"},
                               (run / "request_bad.log").string());
  ASSERT_GT(q, 0);
  EXPECT_EQ(wait_exit(q, 30s), 2) << read_file(run / "request_bad.log");
  reap(q);
}
