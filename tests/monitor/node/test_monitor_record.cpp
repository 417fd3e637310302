// The monitor's append-only record (monitor/node/monitor_record.h): written as it goes, continued
// by a restarted monitor, read back after a crash that tore its last line, and the report rebuilt
// from it marked incomplete. In-memory bus, scans with closed-form RMS.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "idl/memory_bus.h"
#include "monitor/node/monitor_node.h"

using namespace scantwin;
using namespace scantwin::net;
namespace fs = std::filesystem;

namespace {

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::path(SCANTWIN_BINARY_DIR) / "tests" / "monitor" / (name + "-" + std::to_string(getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// Scan `id`: x constant `x` count in 2 regions of 500 samples (RMS = |x|).
ScanRecord flat_scan(double x) {
  ScanRecord rec;
  for (int r = 1; r <= 2; ++r) {
    RegionRecord rr;
    rr.region = r;
    rr.sample_period_s = 1e-3;
    rr.error = Eigen::MatrixXd::Zero(6, 500);
    rr.error.row(0).setConstant(x);
    rr.t_s.resize(500);
    for (int i = 0; i < 500; ++i) rr.t_s[static_cast<std::size_t>(i)] = i * 1e-3;
    rec.regions.push_back(rr);
  }
  return rec;
}

void publish_scan(Writer<ErrorChunkMsg>& w, std::uint32_t id, std::uint32_t design, double x, std::uint64_t& seq) {
  for (const auto& c : split_into_chunks(flat_scan(x), id, design, 300, seq)) w.write(c);
}

void drain(monitor::MonitorNode& m) {
  for (int i = 0; i < 100 && m.step(std::chrono::milliseconds(0));) ++i;
}

std::string slurp(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

}  // namespace

TEST(MonitorRecord, ARestartedMonitorContinuesTheRecordAndMarksTheScansItMissed) {
  const fs::path dir = fresh_dir("continue");
  auto domain = std::make_shared<MemoryDomain>();
  MemoryBus twin(domain);
  auto w = twin.writer(topics::errors);
  auto fw = twin.writer(topics::filters);
  std::uint64_t seq = 0;
  monitor::MonitorOptions mo;
  mo.scans = 4;
  mo.live_table = false;
  mo.publish_rms = false;
  mo.out_dir = dir.string();
  {
    MemoryBus side(domain);
    monitor::MonitorNode first(side, mo);
    publish_scan(*w, 1, 0, 3.0, seq);
    FilterSetMsg f;
    f.design_id = 5;
    f.designer = "test";
    f.based_on_scan = 1;
    f.axes[0].filters.push_back(PeakFilter{41.1, 0.2, 0.01});
    fw->write(f);
    drain(first);
    ASSERT_EQ(first.scans().size(), 1u);
    // The record holds the scan now, before any report: a crash here keeps it.
    EXPECT_NE(slurp(dir / "record.jsonl").find("\"type\":\"scan\""), std::string::npos);
    EXPECT_FALSE(fs::exists(dir / "report.json"));
    // The first monitor "dies" here (no write_report); scan 2 goes by while it is down.
  }
  publish_scan(*w, 2, 5, 1.0, seq);
  MemoryBus side2(domain);
  mo.resume = true;
  monitor::MonitorNode second(side2, mo);
  EXPECT_EQ(second.starts(), 2);
  ASSERT_EQ(second.scans().size(), 1u);
  EXPECT_EQ(second.scans()[0].scan_id, 1u);
  EXPECT_NEAR(second.scans()[0].whole.rms[0], 3.0, 1e-12);
  EXPECT_EQ(second.filters().count(5), 1u) << "filter sets come back from the record";
  publish_scan(*w, 3, 5, 1.0, seq);
  publish_scan(*w, 4, 5, 1.0, seq);
  publish_scan(*w, 5, 5, 1.0, seq);
  drain(second);
  ASSERT_TRUE(second.done());
  const auto j = second.report();
  ASSERT_EQ(j["scans"].size(), 4u);
  EXPECT_EQ(j["lost_scans"], nlohmann::json::array({2}));
  EXPECT_FALSE(j["complete"].get<bool>());
  EXPECT_NE(j["incomplete"][0].get<std::string>().find("scan(s) 2 missing"), std::string::npos) << j["incomplete"];
  EXPECT_EQ(j["monitor_starts"], 2);
  // The change 0 -> 5 pools scan 1 (first life) against scans 3..5 (second life).
  ASSERT_EQ(j["changes"].size(), 1u);
  EXPECT_NEAR(j["changes"][0]["rms_before"]["x"].get<double>(), 3.0, 1e-12);
  EXPECT_NEAR(j["changes"][0]["rms_after"]["x"].get<double>(), 1.0, 1e-12);
}

TEST(MonitorRecord, ATornLastLineIsSkippedAndTheReportIsRebuiltMarkedIncomplete) {
  const fs::path dir = fresh_dir("torn");
  auto domain = std::make_shared<MemoryDomain>();
  MemoryBus twin(domain), side(domain);
  auto w = twin.writer(topics::errors);
  std::uint64_t seq = 0;
  monitor::MonitorOptions mo;
  mo.live_table = false;
  mo.publish_rms = false;
  mo.out_dir = dir.string();
  {
    monitor::MonitorNode m(side, mo);
    publish_scan(*w, 1, 0, 2.0, seq);
    publish_scan(*w, 2, 0, 4.0, seq);
    drain(m);
    ASSERT_EQ(m.scans().size(), 2u);
  }
  // A crash in the middle of a line: half of a third scan line, no newline.
  const std::string rec = slurp(dir / "record.jsonl");
  const auto last = rec.rfind("{\"", rec.size() - 2);
  { std::ofstream(dir / "record.jsonl", std::ios::app) << rec.substr(last, 40); }
  ASSERT_TRUE(monitor::rebuild_report_from_record(dir.string(), "the monitor was killed"));
  std::ifstream f(dir / "report.json");
  const auto j = nlohmann::json::parse(f);
  ASSERT_EQ(j["scans"].size(), 2u);
  EXPECT_NEAR(j["scans"][1]["rms"]["x"].get<double>(), 4.0, 1e-12);
  EXPECT_FALSE(j["complete"].get<bool>());
  const std::string why = j["incomplete"].dump();
  EXPECT_NE(why.find("rebuilt from the record: the monitor was killed"), std::string::npos) << why;
  EXPECT_NE(why.find("torn"), std::string::npos) << why;
  // A malformed line that is not the last is an error naming the file and line.
  { std::ofstream(dir / "record.jsonl", std::ios::app) << "\n{\"type\":\"scan\"}\n"; }
  try {
    monitor::read_record(dir.string());
    FAIL() << "a malformed middle line was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("record.jsonl:"), std::string::npos) << e.what();
  }
}
