// The monitor node's live state (live_view.h) on the in-memory bus, without HTTP: what it publishes
// after each pass equals its report (before/after, scans), the designed axis's spectrum peaks at the
// sine's frequency with the sine's amplitude (closed form), the filter sets' events are listed with
// their reason, the processes seen on the status topic are listed, and the last state is final.
#include <gtest/gtest.h>

#include <cmath>

#include <nlohmann/json.hpp>

#include "idl/memory_bus.h"
#include "idl/scan_assembler.h"
#include "monitor/node/live_view.h"
#include "monitor/node/monitor_node.h"

using namespace scantwin;
using namespace scantwin::net;
using nlohmann::json;

namespace {

ScanRecord sine_scan(double A, double f0_hz) {
  constexpr double kT = 1e-3;  // s
  constexpr int kSamples = 4000;  // 4 s: 26 periods of 6.5 Hz
  const Eigen::ArrayXd t = Eigen::ArrayXd::LinSpaced(kSamples, 0.0, (kSamples - 1) * kT);
  ScanRecord rec;
  rec.regions.resize(2);
  for (std::size_t k = 0; k < rec.regions.size(); ++k) {
    RegionRecord& rr = rec.regions[k];
    rr.region = static_cast<int>(k) + 1;
    rr.sample_period_s = kT;
    rr.error = Eigen::MatrixXd::Zero(6, kSamples);
    rr.error.row(0) = (A * (2.0 * M_PI * f0_hz * t).sin()).matrix().transpose();  // x
    rr.error.row(3).setConstant(0.5 * rr.region);                                  // z
  }
  return rec;
}

}  // namespace

// A monitor that ends after two scans, on an in-memory domain shared with the test's writers.
struct Rig {
  static monitor::MonitorOptions two_scans() {
    monitor::MonitorOptions o;
    o.scans = 2;
    o.live_table = false;
    return o;
  }
  std::shared_ptr<MemoryDomain> domain = std::make_shared<MemoryDomain>();
  MemoryBus twin_side{domain}, monitor_side{domain};
  monitor::MonitorNode mon{monitor_side, two_scans()};
};

TEST(MonitorLive, StateFollowsTheScansAndEndsFinal) {
  Rig rig;
  monitor::MonitorNode& mon = rig.mon;
  MemoryBus& twin_side = rig.twin_side;
  monitor::LiveView view;
  mon.attach_live(&view);
  auto errors = twin_side.writer(topics::errors);
  auto status = twin_side.writer(topics::status);
  auto filters = twin_side.writer(topics::filters);

  StatusMsg s;
  s.process = "stage_sim";
  s.pid = 42;
  s.state = ProcessState::running;
  s.event = StatusEvent::heartbeat;
  s.text = "scanning";
  status->write(s);
  std::uint64_t seq = 0;
  const double f0 = 6.5;
  for (const auto& c : split_into_chunks(sine_scan(10.0, f0), 1, 0, 700, seq)) errors->write(c);
  while (view.snapshot().version == 0 || json::parse(view.snapshot().json)["scans"].empty())
    ASSERT_TRUE(mon.step(std::chrono::milliseconds(0)));
  json st = json::parse(view.snapshot().json);
  EXPECT_FALSE(st["final"].get<bool>());
  ASSERT_EQ(st["scans"].size(), 1u);
  EXPECT_EQ(st["scans"][0]["rms"]["x"].get<double>(), mon.report()["scans"][0]["rms"]["x"].get<double>());
  // The spectrum of x (no filter set yet: the designed axis is x): a sine of amplitude 10 at 6.5 Hz.
  const auto& f = st["spectrum"]["f_hz"];
  const auto& amp = st["spectrum"]["last"]["amplitude"];
  ASSERT_EQ(f.size(), amp.size());
  std::size_t best = 0;
  for (std::size_t k = 1; k < amp.size(); ++k)
    if (amp[k].get<double>() > amp[best].get<double>()) best = k;
  EXPECT_NEAR(f[best].get<double>(), f0, 0.025 * f0);  // grid spacing 2.3 %
  EXPECT_NEAR(amp[best].get<double>(), 10.0, 0.6);     // the Hann window's scalloping at most ~1.4 dB off-bin
  EXPECT_EQ(st["spectrum"]["axis"], "x");
  EXPECT_EQ(st["spectrum"]["unfiltered"]["scan_id"], 1);
  // The stage's heartbeat: listed with its pid and state.
  bool seen = false;
  for (const auto& p : st["processes"])
    if (p["process"] == "stage_sim") {
      seen = true;
      EXPECT_EQ(p["pid"], 42);
      EXPECT_EQ(p["state"], "running");
      EXPECT_GE(p["last_sample_age_s"].get<double>(), 0.0);
    }
  EXPECT_TRUE(seen);

  // A filter set on tz (the designed axis then), rejected once with a reason, then applied.
  FilterSetMsg fs;
  fs.design_id = 7;
  fs.designer = "designer";
  fs.based_on_scan = 1;
  fs.axes[2].filters.push_back(PeakFilter{2 * M_PI * f0, 0.7, 0.03});
  filters->write(fs);
  s.event = StatusEvent::filter_rejected;
  s.design_id = 7;
  s.text = "rejected filter set 7: circle condition violated at 41 Hz";
  status->write(s);
  s.event = StatusEvent::filter_applied;
  s.text = "applied filter set 7";
  status->write(s);
  s.event = StatusEvent::info;  // not a filter set's event: not in the list
  s.text = "something else";
  status->write(s);
  for (const auto& c : split_into_chunks(sine_scan(4.0, f0), 2, 7, 700, seq)) errors->write(c);
  EXPECT_EQ(mon.run(), 0);  // the second scan ends the run
  const monitor::LiveView::Snapshot last = view.snapshot();
  EXPECT_TRUE(last.final);
  st = json::parse(last.json);
  EXPECT_TRUE(st["final"].get<bool>());
  const json report = mon.report();
  EXPECT_EQ(st["changes"], report["changes"]);
  ASSERT_EQ(st["changes"].size(), 1u);
  EXPECT_NEAR(st["changes"][0]["rms_before"]["x"].get<double>(), 10.0 / std::sqrt(2.0), 1e-9);
  EXPECT_NEAR(st["changes"][0]["rms_after"]["x"].get<double>(), 4.0 / std::sqrt(2.0), 1e-9);
  EXPECT_EQ(st["scans"], report["scans"]);
  EXPECT_EQ(st["filters"], report["filters"]);
  ASSERT_EQ(st["events"].size(), 2u);
  EXPECT_EQ(st["events"][0]["event"], "filter_rejected");
  EXPECT_EQ(st["events"][0]["text"], "rejected filter set 7: circle condition violated at 41 Hz");
  EXPECT_EQ(st["events"][1]["event"], "filter_applied");
  EXPECT_EQ(st["spectrum"]["axis"], "tz");
  EXPECT_EQ(st["spectrum"]["last"]["scan_id"], 2);
  EXPECT_EQ(st["spectrum"]["last"]["axis"], "tz");  // tz is zero in these scans
  for (const auto& v : st["spectrum"]["last"]["amplitude"]) EXPECT_EQ(v.get<double>(), 0.0);
  EXPECT_EQ(st["spectrum"]["unfiltered"]["axis"], "x");
}
