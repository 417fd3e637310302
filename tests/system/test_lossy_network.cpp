// Issue 19 item 6: the distributed twin over a network that drops 20 % of its packets.
//
// How the loss is made, and why this way. The test process moves itself into a private network
// namespace (unshare(CLONE_NEWNET): a new, empty network stack with only its own loopback), brings
// lo up and adds, in that namespace only, the kernel rules
//     iptables -A INPUT -i lo -p udp -m statistic --mode random --probability 0.2 -j DROP
//     iptables -A INPUT -i lo -p udp -j ACCEPT            (counts what got through)
// so every UDP datagram between the processes (discovery, DDS-Security handshakes, heartbeats,
// ACKNACKs, data, retransmissions) is dropped with probability 0.2 by the kernel, as a lossy link
// would. Everything started by the test (`twin run` and its three children) inherits the namespace.
// Chosen over Fast DDS's test_UDPv4TransportDescriptor because it needs no product code (no
// test-only transport option that could be on by mistake), tests the shipped profile and binaries
// exactly as users run them, and drops at the kernel, below Fast DDS; the kernel has no netem, the
// statistic match of iptables (Debian package iptables, setup.sh) does the same for drops.
// Shared memory cannot bypass the loss: `twin run` starts its children with the default participant
// profile scantwin_participant of idl/scantwin_dds_profiles.xml, UDPv4 on 127.0.0.1 only, Fast DDS's
// built-in transports (which would add SHM) off, data sharing off; SHM is the opt-in profile
// scantwin_participant_shm, chosen only with --dds-profiles/--shm, which the launcher never passes
// (checked below on the run's commands.txt).
// Clean-up: nothing to trap. The namespace and its rules belong to this test process and its
// children; the kernel frees them when the last of them exits (even on a crash). The test returns
// to the original namespace at its end (setns), so later tests of the same process see no loss.
// Needs root (CI runs as root); skipped, saying so, otherwise.
//
// What is counted (0 samples lost on the reliable topics):
//   - every scan's error chunks: the monitor's stream counters (sequence gaps, Fast DDS lost
//     samples, chunks = scans x chunks per scan), each scan's samples per region = the scenario's,
//     and its RMS equal to the RMS the twin computed from the same samples before sending them;
//     in the insecure run also a third reader (this test) that checks the chunk sequence numbers
//     are contiguous and every scan it saw whole is complete;
//   - the FRF: the designer and the monitor received FRF 1 (1000 points);
//   - the filter set: the twin accepted the set the designer published, the monitor recorded the
//     same set, and (insecure run) this test received it with the same coefficients;
//   - the RMS reports (insecure run: under DDS-Security no role may read scantwin/rms): every
//     (scan, region) the monitor reported, region 0 = whole scan, exactly once, equal to report.json;
//   - the run passes with its expectations (twin run exit 0, every expectation PASS).
#include <gtest/gtest.h>
#include <fcntl.h>
#include <sched.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <memory>
#include <regex>
#include <set>
#include <string>

#include <nlohmann/json.hpp>

#include "idl/fastdds/fastdds_bus.h"
#include "tests/idl/fastdds/dds_test_util.h"
#include "tests/system/system_util.h"
#include "twin/axes.h"

using namespace scantwin;
using namespace scantwin::net;
using namespace scantwin::net::testing;
using namespace std::chrono_literals;
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr double kLoss = 0.2;  // probability that the kernel drops one UDP datagram
const std::string kScenario = std::string(SCANTWIN_SOURCE_DIR) + "/scenarios/paper_x_axis.yaml";
// paper_x_axis.yaml: 4 regions of 24,000 samples (12 s at 2 kHz), 1000 samples per chunk.
constexpr int kRegions = 4;
constexpr std::uint64_t kRegionSamples = 24000;
constexpr std::uint64_t kChunksPerScan = 96;

// Runs a shell command in this process's (network) namespace; its exit status.
int sh(const std::string& cmd) { return std::system(cmd.c_str()); }

// The lossy loopback of this process; see the header comment.
class LossyLoopback {
 public:
  LossyLoopback() {
    original_ = ::open("/proc/self/ns/net", O_RDONLY | O_CLOEXEC);
    if (original_ < 0 || ::unshare(CLONE_NEWNET) != 0) {
      error_ = std::string("unshare(CLONE_NEWNET): ") + std::strerror(errno);
      return;
    }
    const std::string p = std::to_string(kLoss);
    if (sh("ip link set lo up") != 0) error_ = "ip link set lo up failed";
    else if (sh("iptables -A INPUT -i lo -p udp -m statistic --mode random --probability " + p + " -j DROP") != 0 ||
             sh("iptables -A INPUT -i lo -p udp -j ACCEPT") != 0)
      error_ = "iptables failed (Debian package iptables; setup.sh installs it)";
  }
  ~LossyLoopback() {
    if (original_ >= 0) {
      if (::setns(original_, CLONE_NEWNET) != 0) std::perror("setns back to the original network namespace");
      ::close(original_);
    }
  }
  const std::string& error() const { return error_; }
  // The rules' packet counters: {dropped, accepted} UDP datagrams on lo so far.
  std::pair<std::uint64_t, std::uint64_t> counters() const {
    std::pair<std::uint64_t, std::uint64_t> c{0, 0};
    FILE* f = ::popen("iptables -L INPUT -v -n -x", "r");
    if (f == nullptr) return c;
    char line[512];
    const std::regex re(R"(^\s*(\d+)\s+\d+\s+(DROP|ACCEPT)\s)");
    while (std::fgets(line, sizeof line, f) != nullptr) {
      std::cmatch m;
      if (std::regex_search(line, m, re)) (m[2] == "DROP" ? c.first : c.second) = std::stoull(m[1]);
    }
    ::pclose(f);
    return c;
  }

 private:
  int original_ = -1;
  std::string error_;
};

// The drop rate really was ~20 %: within 5 standard deviations of a binomial count.
void expect_loss_rate(const std::pair<std::uint64_t, std::uint64_t>& c) {
  const double n = static_cast<double>(c.first + c.second);
  ASSERT_GT(n, 1000.0) << "hardly any UDP traffic went over the lossy loopback";
  const double rate = static_cast<double>(c.first) / n;
  std::printf("lossy loopback: %llu of %.0f UDP datagrams dropped (%.1f %%)\n",
              static_cast<unsigned long long>(c.first), n, 100.0 * rate);
  EXPECT_NEAR(rate, kLoss, 5.0 * std::sqrt(kLoss * (1 - kLoss) / n));
}

// "scan N done (design D, C chunks, ...): RMS x X y Y tz .. z .. tx .. ty .." of the twin's log.
struct TwinScan {
  unsigned design = 0, chunks = 0;
  std::array<double, kNumAxes> rms{};
};
std::map<unsigned, TwinScan> twin_scans(const std::string& log) {
  std::map<unsigned, TwinScan> out;
  const std::regex re(
      R"(scan (\d+) done \(design (\d+), (\d+) chunks,.*RMS x ([0-9.]+) y ([0-9.]+) tz ([0-9.]+) z ([0-9.]+) tx ([0-9.]+) ty ([0-9.]+))");
  for (std::sregex_iterator it(log.begin(), log.end(), re), end; it != end; ++it) {
    TwinScan s;
    s.design = std::stoul((*it)[2]);
    s.chunks = std::stoul((*it)[3]);
    for (int a = 0; a < kNumAxes; ++a) s.rms[a] = std::stod((*it)[4 + a]);  // x y tz z tx ty = axis order
    out[std::stoul((*it)[1])] = s;
  }
  return out;
}

// What both runs must show in their report folder and logs: every chunk, the FRF, the filter set.
void expect_nothing_lost(const fs::path& run, const json& report) {
  const json& st = report["stream"];
  EXPECT_EQ(st["sequence_gaps"], 0);
  EXPECT_EQ(st["reader_lost_samples"], 0);
  EXPECT_EQ(st["dropped_scans"], 0);
  EXPECT_EQ(st["writer_restarts"], 0);
  EXPECT_TRUE(report["complete"].get<bool>()) << report["incomplete"].dump();
  EXPECT_TRUE(report["lost_scans"].empty()) << report["lost_scans"].dump();
  for (const auto& [topic, n] : report["rejected_samples"].items()) EXPECT_EQ(n, 0) << "rejected samples on " << topic;
  const auto& scans = report["scans"];
  ASSERT_GE(scans.size(), 3u);
  EXPECT_EQ(st["completed_scans"], scans.size());
  // The chunks the monitor took: every one of its complete scans, and at most the start of the next
  // (the twin goes on scanning until the run stops it).
  EXPECT_GE(st["chunks"].get<std::uint64_t>(), kChunksPerScan * scans.size());
  EXPECT_LT(st["chunks"].get<std::uint64_t>(), kChunksPerScan * (scans.size() + 1));
  // The monitor's RMS from the samples it received = the twin's RMS from the samples it sent
  // (the log prints 3 decimals): a lost or altered chunk would show.
  const auto twin = twin_scans(read_file(run / "logs" / "stage_sim.log"));
  for (const auto& s : scans) {
    const unsigned id = s["scan_id"];
    ASSERT_EQ(s["regions"].size(), static_cast<std::size_t>(kRegions)) << "scan " << id;
    for (const auto& r : s["regions"]) EXPECT_EQ(r["samples"], kRegionSamples) << "scan " << id;
    EXPECT_EQ(s["samples"], kRegions * kRegionSamples) << "scan " << id;
    ASSERT_TRUE(twin.count(id)) << "scan " << id << " not in the twin's log";
    EXPECT_EQ(twin.at(id).chunks, kChunksPerScan);
    EXPECT_EQ(twin.at(id).design, s["design_id"].get<unsigned>()) << "scan " << id;
    for (int a = 0; a < kNumAxes; ++a)
      EXPECT_NEAR(s["rms"][axis_name(a)].get<double>(), twin.at(id).rms[a], 6e-4) << "scan " << id << " " << axis_name(a);
  }
  // The FRF reached the designer and the monitor.
  const std::string designer = read_file(run / "logs" / "designer.log");
  EXPECT_NE(designer.find("received FRF 1 ('paper_x_axis', 1000 points, measured)"), std::string::npos) << designer;
  ASSERT_EQ(report["frf"].size(), 1u);
  EXPECT_EQ(report["frf"][0]["frf_id"], 1);
  // The filter set: published by the designer, accepted and applied by the twin, recorded by the monitor.
  ASSERT_EQ(report["filters"].size(), 1u);
  const json& f = report["filters"][0];
  const unsigned id = f["design_id"];
  EXPECT_NE(designer.find("published filter set " + std::to_string(id)), std::string::npos) << designer;
  const std::string twin_log = read_file(run / "logs" / "stage_sim.log");
  EXPECT_NE(twin_log.find("accepted filter set " + std::to_string(id) + " from 'designer'"), std::string::npos) << twin_log;
  EXPECT_NE(twin_log.find("passed probation"), std::string::npos) << twin_log;
  EXPECT_TRUE(report["rejected"].empty()) << report["rejected"].dump();
  EXPECT_TRUE(report["reverted"].empty()) << report["reverted"].dump();
  // The twin's log line of the accepted set shows the coefficients the monitor recorded.
  const auto& xf = f["axes"]["x"]["filters"];
  ASSERT_EQ(xf.size(), 1u);
  char omega[32];
  // 5 significant digits: the twin's status line (describe() in stage_sim/node/node_twin.cpp)
  std::snprintf(omega, sizeof omega, "omega %.5g rad/s", xf[0]["omega_rad_s"].get<double>());
  EXPECT_NE(twin_log.find(omega), std::string::npos) << omega << "\n" << twin_log;
}

// Only the UDP profile: no opt-in SHM profile in any child's command.
void expect_udp_only(const fs::path& run) {
  const std::string cmds = read_file(run / "commands.txt");
  ASSERT_FALSE(cmds.empty());
  EXPECT_EQ(cmds.find("--dds-profiles"), std::string::npos) << cmds;
  EXPECT_EQ(cmds.find("shm"), std::string::npos) << cmds;
}

void expect_passed(int rc, const std::string& out) {
  EXPECT_EQ(rc, 0) << out;
  EXPECT_EQ(out.find("[FAIL]"), std::string::npos) << out;
  EXPECT_NE(out.find("[PASS] no lost error chunks (0 sequence gaps, 0 lost samples"), std::string::npos) << out;
  EXPECT_NE(out.find("Supervision: no process ended before the run did"), std::string::npos) << out;
}

json read_report(const fs::path& run) {
  std::ifstream f(run / "report" / "report.json");
  return json::parse(f);
}

}  // namespace

// Each test in its own lossy namespace (entered in SetUp, left when the fixture goes), with a new
// test folder DIR and the run folder DIR/run.
class LossyNetwork : public ::testing::Test {
 protected:
  void SetUp() override {
    if (::geteuid() != 0) GTEST_SKIP() << "needs root for a private network namespace and iptables (CI runs as root)";
    dir = work_dir();
    run = dir / "run";
    net = std::make_unique<LossyLoopback>();
    ASSERT_TRUE(net->error().empty()) << net->error();
  }
  // After `twin run` ended with `rc`: its time and output, the loss rate, its verdict, UDP only.
  std::string finish(const char* what, std::chrono::steady_clock::time_point t0, int rc) {
    std::printf("%s over the lossy loopback: %.1f s\n", what,
                std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    const std::string out = read_file(dir / "twin_run.log");
    std::printf("%s", out.c_str());
    expect_loss_rate(net->counters());
    expect_passed(rc, out);
    expect_udp_only(run);
    return out;
  }
  fs::path dir, run;
  std::unique_ptr<LossyLoopback> net;
};

// The default, secure run (DDS-Security handshakes over the lossy link too) with its expectations.
TEST_F(LossyNetwork, SecureTwinRunLosesNothingAtTwentyPercentPacketLoss) {
  const auto t0 = std::chrono::steady_clock::now();
  const pid_t p = start_twin_run(kScenario, {"--run-dir", run.string(), "--grace", "30"},
                                 private_domain_id(test_name()), dir / "twin_run.log");
  ASSERT_GT(p, 0);
  const int rc = wait_exit(p, 240s);
  reap(p);
  const std::string out = finish("twin run", t0, rc);
  EXPECT_NE(out.find("DDS-Security on"), std::string::npos) << out;
  expect_nothing_lost(run, read_report(run));
}

// The same run with the explicit --insecure opt-out, so that a third participant (this test) may
// read everything the run publishes, the RMS reports among them, and count it itself.
TEST_F(LossyNetwork, EveryChunkFilterSetAndRmsReportArrivesAtTwentyPercentPacketLoss) {
  const int domain = private_domain_id(test_name());
  const std::uint64_t run_id = 0x5ca77e57u;
  FastDdsBusOptions bo;
  bo.domain_id = domain;
  bo.run_id = run_id;
  bo.participant_name = "test_lossy_observer";
  auto bus = make_fastdds_bus(bo);
  auto rms_in = bus->reader(topics::rms);
  auto filters_in = bus->reader(topics::filters);
  auto frf_in = bus->reader(topics::frf);
  auto errors_in = bus->reader(topics::errors);

  std::map<std::pair<unsigned, unsigned>, RmsReportMsg> rms;  // (scan, region) -> report
  unsigned rms_duplicates = 0;
  std::vector<FilterSetMsg> sets;
  std::vector<FrequencyResponseMsg> frfs;
  std::vector<std::uint64_t> seqs;
  std::map<unsigned, std::map<unsigned, std::uint64_t>> scan_samples;  // scan -> region -> samples seen
  auto drain = [&] {
    RmsReportMsg r;
    while (rms_in->take(r)) rms_duplicates += !rms.emplace(std::make_pair(r.scan_id, r.region), r).second;
    FilterSetMsg f;
    while (filters_in->take(f)) sets.push_back(f);
    FrequencyResponseMsg q;
    while (frf_in->take(q)) frfs.push_back(q);
    ErrorChunkMsg c;
    while (errors_in->take(c)) {
      seqs.push_back(c.sequence_number);
      scan_samples[c.scan_id][c.region] += c.num_samples();
    }
  };

  const auto t0 = std::chrono::steady_clock::now();
  const pid_t p = start_twin_run(kScenario,
                                 {"--run-dir", run.string(), "--grace", "30", "--insecure", "--run-id", std::to_string(run_id),
                                  "--extra-readers", "1"},
                                 domain, dir / "twin_run.log");
  ASSERT_GT(p, 0);
  int rc = -1;
  while ((rc = wait_exit(p, 0ms)) == -1 && std::chrono::steady_clock::now() - t0 < 240s) {
    drain();
    bus->wait(50ms);
  }
  reap(p);
  drain();
  finish("twin run --insecure, with a third reader,", t0, rc);
  const json report = read_report(run);
  expect_nothing_lost(run, report);

  // RMS reports: every (scan, region) of the report, once, with the report's values.
  EXPECT_EQ(rms_duplicates, 0u);
  EXPECT_EQ(rms_in->lost_samples(), 0u);
  EXPECT_EQ(rms_in->rejected_samples(), 0u) << rms_in->last_rejection();
  const auto& scans = report["scans"];
  EXPECT_EQ(rms.size(), scans.size() * (kRegions + 1));
  for (const auto& s : scans) {
    const unsigned id = s["scan_id"];
    std::vector<std::pair<unsigned, const json*>> want = {{0u, &s["rms"]}};
    for (const auto& r : s["regions"]) want.emplace_back(r["region"].get<unsigned>(), &r["rms"]);
    for (const auto& [region, values] : want) {
      const auto it = rms.find({id, region});
      ASSERT_NE(it, rms.end()) << "no RMS report of scan " << id << " region " << region;
      EXPECT_EQ(it->second.design_id, s["design_id"].get<unsigned>());
      for (int a = 0; a < kNumAxes; ++a)
        EXPECT_DOUBLE_EQ(it->second.rms[a], (*values)[axis_name(a)].get<double>()) << id << "/" << region << " " << axis_name(a);
    }
  }
  // The filter set and the FRF, as the monitor recorded them.
  ASSERT_EQ(sets.size(), 1u);
  const json& f = report["filters"][0];
  EXPECT_EQ(sets[0].design_id, f["design_id"].get<unsigned>());
  ASSERT_EQ(sets[0].axes[0].filters.size(), 1u);
  EXPECT_DOUBLE_EQ(sets[0].axes[0].filters[0].omega_rad_s, f["axes"]["x"]["filters"][0]["omega_rad_s"].get<double>());
  EXPECT_DOUBLE_EQ(sets[0].axes[0].filters[0].rho, f["axes"]["x"]["filters"][0]["rho"].get<double>());
  EXPECT_DOUBLE_EQ(sets[0].axes[0].filters[0].eta, f["axes"]["x"]["filters"][0]["eta"].get<double>());
  ASSERT_EQ(frfs.size(), 1u);
  EXPECT_EQ(frfs[0].frf_id, 1u);
  EXPECT_EQ(frfs[0].freq_hz.size(), 1000u);
  // Error chunks as a third reader saw them: contiguous sequence numbers, every scan whole but the
  // one the run's end cut off.
  EXPECT_EQ(errors_in->lost_samples(), 0u);
  EXPECT_EQ(errors_in->rejected_samples(), 0u) << errors_in->last_rejection();
  ASSERT_FALSE(seqs.empty());
  for (std::size_t i = 1; i < seqs.size(); ++i) ASSERT_EQ(seqs[i], seqs[i - 1] + 1) << "chunk " << i;
  ASSERT_GE(scan_samples.size(), scans.size());
  const unsigned last = scan_samples.rbegin()->first;
  for (const auto& [scan, regions] : scan_samples) {
    if (scan == last) continue;
    ASSERT_EQ(regions.size(), static_cast<std::size_t>(kRegions)) << "scan " << scan;
    for (const auto& [region, n] : regions) EXPECT_EQ(n, kRegionSamples) << "scan " << scan << " region " << region;
  }
  std::printf("third reader: %zu chunks (sequence %llu..%llu), %zu RMS reports, %zu filter set(s), %zu FRF(s)\n",
              seqs.size(), static_cast<unsigned long long>(seqs.front()), static_cast<unsigned long long>(seqs.back()),
              rms.size(), sets.size(), frfs.size());
  bus.reset();  // the participant goes before the namespace (the fixture)
}
