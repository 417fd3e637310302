// The monitor node's RMS accounting on the in-memory bus, against closed forms.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "idl/memory_bus.h"
#include "idl/scan_assembler.h"
#include "monitor/node/monitor_node.h"

using namespace scantwin;
using namespace scantwin::net;

TEST(Monitor, RmsPerRegionScanAndChangeMatchClosedForms) {
  auto domain = std::make_shared<MemoryDomain>();
  MemoryBus twin_side(domain), monitor_side(domain);
  monitor::MonitorOptions mo;
  mo.scans = 2;
  mo.live_table = false;
  monitor::MonitorNode mon(monitor_side, mo);
  auto w = twin_side.writer(topics::errors);
  // Scan 1 (design 0): x = A sin(2 pi f t) with A = 10, f = 6.5 Hz over 13 whole periods; y = 2.
  // Scan 2 (design 5): A = 4. RMS of a sine over whole periods = A / sqrt(2).
  const double T = 1e-3, f0 = 6.5;
  const int n = 2000;  // 2 s = 13 periods
  std::uint64_t seq = 0;
  for (int scan = 1; scan <= 2; ++scan) {
    const double A = scan == 1 ? 10.0 : 4.0;
    ScanRecord rec;
    for (int r = 1; r <= 2; ++r) {
      RegionRecord rr;
      rr.region = r;
      rr.sample_period_s = T;
      rr.error = Eigen::MatrixXd::Zero(6, n);
      for (int i = 0; i < n; ++i) {
        rr.error(0, i) = A * std::sin(2.0 * M_PI * f0 * i * T);
        rr.error(1, i) = 2.0 * r;  // region 1: 2, region 2: 4
      }
      rec.regions.push_back(rr);
    }
    for (const auto& c : split_into_chunks(rec, scan, scan == 1 ? 0 : 5, 700, seq)) w->write(c);
  }
  while (mon.step(std::chrono::milliseconds(0))) {
  }
  ASSERT_TRUE(mon.done());
  ASSERT_EQ(mon.scans().size(), 2u);
  const auto& s1 = mon.scans()[0];
  EXPECT_NEAR(s1.whole.rms[0], 10.0 / std::sqrt(2.0), 1e-9);
  EXPECT_NEAR(s1.regions[0].rms[1], 2.0, 1e-12);
  EXPECT_NEAR(s1.regions[1].rms[1], 4.0, 1e-12);
  EXPECT_NEAR(s1.whole.rms[1], std::sqrt((4.0 + 16.0) / 2.0), 1e-12);
  EXPECT_EQ(s1.whole.samples, 2u * n);
  EXPECT_NEAR(s1.dominant_x_hz, f0, 0.02 * f0);
  const auto ch = mon.changes();
  ASSERT_EQ(ch.size(), 1u);
  EXPECT_EQ(ch[0].from_design, 0u);
  EXPECT_EQ(ch[0].to_design, 5u);
  EXPECT_NEAR(ch[0].before[0], 10.0 / std::sqrt(2.0), 1e-9);
  EXPECT_NEAR(ch[0].after[0], 4.0 / std::sqrt(2.0), 1e-9);
  const auto j = mon.report();
  EXPECT_EQ(j["stream"]["sequence_gaps"], 0);
  EXPECT_NEAR(j["changes"][0]["change_pct"]["x"].get<double>(), -60.0, 1e-6);
}

