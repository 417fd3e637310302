// Scan reassembly from error chunks (idl/scan_assembler.h): exact scans, never partial data.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "idl/scan_assembler.h"

using namespace scantwin;
using namespace scantwin::net;

TEST(ScanAssembler, ChunksReassembleTheExactScan) {
  ScanRecord scan;
  std::mt19937_64 rng(5);
  std::normal_distribution<double> n(0.0, 3.0);
  for (int r = 1; r <= 3; ++r) {
    RegionRecord rr;
    rr.region = r;
    rr.sample_period_s = 5e-4;
    const int len = 1000 * r + 37;
    rr.error.resize(6, len);
    for (int i = 0; i < len; ++i)
      for (int a = 0; a < 6; ++a) rr.error(a, i) = n(rng);
    rr.t_s.resize(len);
    scan.regions.push_back(rr);
  }
  std::uint64_t seq = 0;
  const auto chunks = split_into_chunks(scan, 4, 2, 256, seq);
  EXPECT_EQ(seq, chunks.size());
  std::size_t expect_chunks = 0;
  for (const auto& r : scan.regions) expect_chunks += (r.error.cols() + 255) / 256;
  EXPECT_EQ(chunks.size(), expect_chunks);
  ScanAssembler a;
  std::optional<CompletedScan> done;
  for (std::size_t i = 0; i < chunks.size(); ++i) {
    auto d = a.add(chunks[i]);
    if (i + 1 < chunks.size()) {
      EXPECT_FALSE(d.has_value());
    } else {
      done = d;
    }
  }
  ASSERT_TRUE(done.has_value());
  EXPECT_EQ(done->scan_id, 4u);
  EXPECT_EQ(done->design_id, 2u);
  ASSERT_EQ(done->record.regions.size(), 3u);
  for (int r = 0; r < 3; ++r) {
    EXPECT_EQ(done->record.regions[r].region, r + 1);
    EXPECT_EQ(done->record.regions[r].error, scan.regions[r].error);
    EXPECT_DOUBLE_EQ(done->record.regions[r].t_s.back(), 5e-4 * (scan.regions[r].error.cols() - 1));
  }
  EXPECT_EQ(a.sequence_gaps(), 0u);
}

TEST(ScanAssembler, GapsAndMidScanJoinsDropTheScanNeverHandOutPartialData) {
  ScanRecord scan;
  RegionRecord rr;
  rr.region = 1;
  rr.sample_period_s = 1e-3;
  rr.error = Eigen::MatrixXd::Ones(6, 3000);
  scan.regions = {rr, rr};
  scan.regions[1].region = 2;
  std::uint64_t seq = 0;
  auto s1 = split_into_chunks(scan, 1, 0, 1000, seq);
  auto s2 = split_into_chunks(scan, 2, 0, 1000, seq);
  auto s3 = split_into_chunks(scan, 3, 0, 1000, seq);
  ScanAssembler a;
  // Joined mid scan 1, lost one chunk of scan 2, scan 3 complete.
  for (std::size_t i = 2; i < s1.size(); ++i) EXPECT_FALSE(a.add(s1[i]));
  for (std::size_t i = 0; i < s2.size(); ++i) {
    if (i != 3) {
      EXPECT_FALSE(a.add(s2[i]));
    }
  }
  std::optional<CompletedScan> got;
  for (const auto& c : s3) got = a.add(c);
  ASSERT_TRUE(got);
  EXPECT_EQ(got->scan_id, 3u);
  EXPECT_EQ(a.sequence_gaps(), 1u);
  EXPECT_EQ(a.completed_scans(), 1u);
  EXPECT_EQ(a.dropped_scans(), 2u);
  // The twin restarts: numbering starts again at 0.
  std::uint64_t seq2 = 0;
  std::optional<CompletedScan> again;
  for (const auto& c : split_into_chunks(scan, 1, 0, 1000, seq2)) again = a.add(c);
  ASSERT_TRUE(again);
  EXPECT_EQ(a.writer_restarts(), 1u);
}

