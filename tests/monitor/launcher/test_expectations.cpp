// `twin run`'s expectations (monitor/launcher/launcher.h) on report.json texts made here.
#include <gtest/gtest.h>

#include <string>

#include <nlohmann/json.hpp>

#include "monitor/launcher/launcher.h"

namespace scantwin::monitor {
namespace {

// The report of a secure lossy CI run (shortened): the designer was slow, the twin ran 14 unfiltered
// scans, the design came from scan 14, whose x error leads at 7.5 Hz (the coarse-stage beam mode),
// while scan 1 leads at 6.547 Hz (cogging). The filter at 7.501 Hz is right for the data it saw.
nlohmann::json report_designed_from_scan(double scan14_dominant_hz) {
  nlohmann::json r = nlohmann::json::parse(R"({
    "scans": [{"scan_id": 1, "design_id": 0, "dominant_x_hz": 6.547},
              {"scan_id": 14, "design_id": 0, "dominant_x_hz": 0},
              {"scan_id": 15, "design_id": 1}],
    "changes": [{"from_design": 0, "to_design": 1, "scans_before": 14, "scans_after": 1,
                 "rms_before": {"x": 44.92, "y": 15.5, "tz": 1.5, "z": 23.8, "tx": 5.2, "ty": 3.8},
                 "rms_after": {"x": 10.93, "y": 15.3, "tz": 1.5, "z": 23.2, "tx": 5.1, "ty": 3.9}}],
    "filters": [{"design_id": 1, "designer": "designer", "based_on_scan": 14,
                 "axes": {"x": {"filters": [{"omega_rad_s": 47.13, "rho": 0.6387, "eta": 0.045391}],
                                "predicted_rms": {"with": 11.0318, "without": 44.4762}}}}],
    "stream": {"sequence_gaps": 0, "reader_lost_samples": 0}})");
  r["scans"][1]["dominant_x_hz"] = scan14_dominant_hz;
  return r;
}

const ExpectationResult& near_dominant(const std::vector<ExpectationResult>& rs) {
  for (const auto& r : rs)
    if (r.text.find("dominant x error frequency") != std::string::npos) return r;
  throw std::runtime_error("no dominant-frequency expectation");
}

TEST(TwinRunExpectations, TheFilterIsComparedWithTheScanItWasDesignedFrom) {
  const auto rs = evaluate_expectations(report_designed_from_scan(7.52), Expectations{});
  for (const auto& r : rs) EXPECT_TRUE(r.passed) << r.text;
  EXPECT_NE(near_dominant(rs).text.find("7.520 Hz (scan 14"), std::string::npos) << near_dominant(rs).text;
}

TEST(TwinRunExpectations, AFilterAwayFromTheLineOfItsScanFails) {
  // Scan 14 led at 6.2 Hz: 7.501 Hz is 21 % off (6.547 Hz of scan 1 would be 14.6 % off too).
  EXPECT_FALSE(near_dominant(evaluate_expectations(report_designed_from_scan(6.2), Expectations{})).passed);
}

TEST(TwinRunExpectations, WithoutTheScanDesignedFromTheFirstUnfilteredScanIsUsed) {
  nlohmann::json r = report_designed_from_scan(7.52);
  r["scans"].erase(1);  // scan 14 not recorded
  const auto& d = near_dominant(evaluate_expectations(r, Expectations{}));
  EXPECT_FALSE(d.passed) << d.text;  // 7.501 Hz vs 6.547 Hz: 14.6 % > 10 %
  EXPECT_NE(d.text.find("6.547 Hz"), std::string::npos) << d.text;
}

}  // namespace
}  // namespace scantwin::monitor
