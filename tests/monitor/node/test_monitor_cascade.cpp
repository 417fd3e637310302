// The monitor records a filter set's WHOLE cascade (issue 20): every peak and the lead/lag of every
// axis in record.jsonl (and back on --resume), report.json "filters", filters.csv (one row per
// section) and filter.json's "cascade", each compared with hand-written expected text.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "designer/io/filter_cascade.h"
#include "idl/memory_bus.h"
#include "monitor/node/monitor_node.h"
#include "monitor/node/monitor_record.h"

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

ScanRecord flat_scan(double x) {
  ScanRecord rec;
  RegionRecord rr;
  rr.region = 1;
  rr.sample_period_s = 1e-3;
  rr.error = Eigen::MatrixXd::Zero(6, 400);
  rr.error.row(0).setConstant(x);
  rr.t_s.resize(400);
  for (int i = 0; i < 400; ++i) rr.t_s[static_cast<std::size_t>(i)] = i * 1e-3;
  rec.regions.push_back(rr);
  return rec;
}

std::string slurp(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

// x: two peaks and a lag (w_z > w_p); y: one peak and a lead.
FilterSetMsg cascade_set() {
  FilterSetMsg f;
  f.design_id = 7;
  f.designer = "test";
  f.based_on_scan = 1;
  f.axes[0].filters = {PeakFilter{41.1, 0.2, 0.01}, PeakFilter{47.12, 0.3, 0.03}};
  f.axes[0].compensator = LeadLag{LeadLagKind::lag, 300.0, 200.0};
  f.axes[0].alpha = 0.09;
  // alpha after each stage (issue 20): alphas without a short decimal form, to be carried bit for bit.
  f.axes[0].alpha_stages = {{"single filter (paper)", 1, 0.1 / 3.0}, {"peak 2 at 7.5 Hz", 2, 0.2 / 3.0},
                            {"compensator", 3, 0.09}};
  f.axes[0].predicted_rms_without = 98.5;
  f.axes[0].predicted_rms_with = 20.25;
  f.axes[1].filters = {PeakFilter{60.0, 0.2, 0.02}};
  f.axes[1].compensator = LeadLag{LeadLagKind::lead, 150.0, 450.0};
  f.axes[1].alpha = 0.02;
  f.axes[1].predicted_rms_without = 15.5;
  f.axes[1].predicted_rms_with = 14.25;
  return f;
}

}  // namespace

TEST(MonitorCascade, EverySectionAndTheCompensatorAreRecordedReportedAndReadBack) {
  const fs::path dir = fresh_dir("cascade");
  auto domain = std::make_shared<MemoryDomain>();
  MemoryBus twin(domain);
  auto w = twin.writer(topics::errors);
  auto fw = twin.writer(topics::filters);
  std::uint64_t seq = 0;
  monitor::MonitorOptions mo;
  mo.scans = 3;
  mo.live_table = false;
  mo.publish_rms = false;
  mo.out_dir = dir.string();
  {
    MemoryBus side(domain);
    monitor::MonitorNode m(side, mo);
    for (const auto& c : split_into_chunks(flat_scan(3.0), 1, 0, 300, seq)) w->write(c);
    fw->write(cascade_set());
    for (std::uint32_t id = 2; id <= 3; ++id)
      for (const auto& c : split_into_chunks(flat_scan(1.0), id, 7, 300, seq)) w->write(c);
    for (int i = 0; i < 100 && m.step(std::chrono::milliseconds(0));) ++i;
    ASSERT_TRUE(m.done());
    m.write_report(dir.string());
  }
  using nlohmann::json;
  // report.json: the compensator with the wire's kind, null where an axis has none.
  const json report = json::parse(slurp(dir / "report.json"));
  ASSERT_EQ(report["filters"].size(), 1u);
  const json& ax = report["filters"][0]["axes"];
  EXPECT_EQ(ax["x"]["compensator"], json::parse(R"({"kind": "lag", "w_z_rad_s": 300.0, "w_p_rad_s": 200.0})"));
  EXPECT_EQ(ax["y"]["compensator"], json::parse(R"({"kind": "lead", "w_z_rad_s": 150.0, "w_p_rad_s": 450.0})"));
  EXPECT_TRUE(ax["z"]["compensator"].is_null());
  EXPECT_EQ(ax["x"]["filters"].size(), 2u);
  // alpha per stage, as on the wire; an axis without stages has an empty list.
  ASSERT_EQ(ax["x"]["alpha_stages"].size(), 3u);
  EXPECT_EQ(ax["x"]["alpha_stages"][1], (json{{"what", "peak 2 at 7.5 Hz"}, {"sections", 2}, {"alpha", 0.2 / 3.0}}));
  EXPECT_EQ(ax["x"]["alpha_stages"][0]["alpha"].get<double>(), 0.1 / 3.0);
  EXPECT_EQ(ax["y"]["alpha_stages"], json::array());

  // filters.csv: one row per section in series order, the older eleven columns first.
  EXPECT_EQ(slurp(dir / "filters.csv"),
            "design_id,designer,based_on_scan,axis,index,omega_rad_s,rho,eta,alpha,predicted_without,predicted_with,kind,"
            "w_z_rad_s,w_p_rad_s\n"
            "7,\"test\",1,x,0,41.1,0.2,0.01,0.09,98.5,20.25,peak,,\n"
            "7,\"test\",1,x,1,47.12,0.3,0.03,0.09,98.5,20.25,peak,,\n"
            "7,\"test\",1,x,2,,,,0.09,98.5,20.25,lag,300,200\n"
            "7,\"test\",1,y,0,60,0.2,0.02,0.02,15.5,14.25,peak,,\n"
            "7,\"test\",1,y,1,,,,0.02,15.5,14.25,lead,150,450\n");

  // filter.json: the single-filter keys hold x's first peak; "cascade" every axis' sections.
  const json fj = json::parse(slurp(dir / "filter.json"));
  EXPECT_EQ(fj["axis"], "x");
  EXPECT_EQ(fj["omega_rad_s"], 41.1);
  EXPECT_EQ(fj["cascade"], json::parse(R"({
    "x": [{"kind": "peak", "omega_rad_s": 41.1, "rho": 0.2, "eta": 0.01},
          {"kind": "peak", "omega_rad_s": 47.12, "rho": 0.3, "eta": 0.03},
          {"kind": "lead", "w_z_rad_s": 300.0, "w_p_rad_s": 200.0}],
    "y": [{"kind": "peak", "omega_rad_s": 60.0, "rho": 0.2, "eta": 0.02},
          {"kind": "lead", "w_z_rad_s": 150.0, "w_p_rad_s": 450.0}]})"));
  EXPECT_EQ(fj["axes"], json::parse(R"({"x": {"feasible": true, "alpha": 0.09}, "y": {"feasible": true, "alpha": 0.02}})"));
  // ... and "cascade_design" the stages of the axes that have them, which the designer's strict reader
  // (designer/io/filter_cascade.h, what the run's report.html is made with) takes as the designer's own.
  EXPECT_FALSE(fj["cascade_design"].contains("y"));
  const auto read = designer::read_filter_cascades(io::read_filter_json((dir / "filter.json").string()), "filter.json");
  ASSERT_EQ(read.count(0), 1u);
  const auto& st = read.at(0).stages;
  ASSERT_EQ(st.size(), 3u);
  EXPECT_EQ(st[0].what, "single filter (paper)");
  EXPECT_EQ(st[0].alpha, 0.1 / 3.0);
  EXPECT_EQ(st[1].alpha, 0.2 / 3.0);
  EXPECT_EQ(st[1].sections, 2);
  EXPECT_EQ(st[2].what, "compensator");
  EXPECT_EQ(read.at(0).alpha_single, 0.1 / 3.0);
  EXPECT_TRUE(read.at(1).stages.empty());

  // The record gives the same set back (a resumed monitor, a rebuilt report).
  const monitor::RecordContents rc = monitor::read_record(dir.string());
  ASSERT_EQ(rc.data.filters.count(7), 1u);
  const FilterSetMsg& back = rc.data.filters.at(7);
  ASSERT_TRUE(back.axes[0].compensator && back.axes[1].compensator);
  EXPECT_EQ(back.axes[0].compensator->kind, LeadLagKind::lag);
  EXPECT_EQ(back.axes[0].compensator->w_z_rad_s, 300.0);
  EXPECT_EQ(back.axes[0].compensator->w_p_rad_s, 200.0);
  EXPECT_EQ(back.axes[1].compensator->kind, LeadLagKind::lead);
  EXPECT_FALSE(back.axes[2].compensator);
  ASSERT_EQ(back.axes[0].alpha_stages.size(), 3u);
  EXPECT_EQ(back.axes[0].alpha_stages[1].alpha, 0.2 / 3.0);
  EXPECT_EQ(monitor::filter_json(back), monitor::filter_json(cascade_set()));
}

TEST(MonitorCascade, ARecordLineWithoutACompensatorKeyIsASetWithoutOne) {
  // Records written before the compensator was recorded have no "compensator" key.
  const fs::path dir = fresh_dir("oldrecord");
  FilterSetMsg f = cascade_set();
  nlohmann::json line = monitor::filter_json(f);
  for (auto& [name, a] : line["axes"].items()) {
    a.erase("compensator");
    a.erase("alpha_stages");  // recorded since issue 20's stages: absent in older lines
  }
  line["type"] = "filter";
  { std::ofstream(dir / "record.jsonl") << R"({"type":"start","pid":1,"epoch_s":0,"resumed":false,"t_s":0})" << "\n"
                                        << line.dump() << "\n"; }
  const monitor::RecordContents rc = monitor::read_record(dir.string());
  ASSERT_EQ(rc.data.filters.count(7), 1u);
  EXPECT_FALSE(rc.data.filters.at(7).axes[0].compensator);
  EXPECT_EQ(rc.data.filters.at(7).axes[0].filters.size(), 2u);
  EXPECT_TRUE(rc.data.filters.at(7).axes[0].alpha_stages.empty());
}
