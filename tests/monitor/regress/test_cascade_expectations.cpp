// expect.cascade (issue 20): phases of a run with the peak filters of the set each ran and their RMS,
// the designer's cascade events, the sets applied; the per-phase golden figures. Hand-built facts.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include <nlohmann/json.hpp>

#include "monitor/regress/expectations.h"

using namespace scantwin;
using namespace scantwin::monitor;

namespace {

const char* kCascade = R"(name: t
seed: 1
expect:
  cascade:
    peak_tolerance: 0.04
    phases:
      - {scans: [1, 1], peaks_hz: {x: []}}
      - {scans: [2, 3], peaks_hz: {x: [6.54]}, rms: {x: {max: 20}}}
      - {scans: [4, 6], peaks_hz: {x: [15.0, 6.54], y: []}, rms: {x: {max: 12, min: 1}, y: {max: 50}}}
    events: {added: {min: 1}, removed: {min: 0}, redesigned: {max: 0}}
    max_applied_sets: 2
)";

ScenarioExpectations parse(const std::string& text) { return parse_scenario_spec(text, "s.yaml").expect; }

std::string error_of(const std::string& text) {
  try {
    parse(text);
  } catch (const ExpectError& e) {
    return e.what();
  }
  return "(accepted)";
}

// Scans 1..6: none, set 1 (one peak at 6.5 Hz), twice; scan 4 still set 1, then set 2 (two peaks).
RunFacts facts() {
  RunFacts f;
  f.launcher_status = 0;
  f.have_report = true;
  f.scans = 6;
  f.scan_ids = {1, 2, 3, 4, 5, 6};
  f.scan_designs = {0, 1, 1, 1, 2, 2};
  f.scan_samples = {100, 100, 100, 100, 100, 300};
  f.scan_rms_x = {60, 15, 15, 40, 10, 5};
  for (std::size_t i = 0; i < 6; ++i) {
    std::array<double, kNumAxes> r{};
    r[0] = f.scan_rms_x[i];
    r[1] = 30.0;
    f.scan_rms.push_back(r);
  }
  f.set_peaks_hz[1][0] = {6.52};
  f.set_peaks_hz[2][0] = {6.52, 15.2};
  f.cascade_added = 1;
  return f;
}

}  // namespace

TEST(CascadeExpectations, ParsesPhasesEventsAndSets) {
  const ScenarioExpectations e = parse(kCascade);
  ASSERT_TRUE(e.cascade);
  const auto& c = *e.cascade;
  EXPECT_DOUBLE_EQ(c.peak_tolerance, 0.04);
  ASSERT_EQ(c.phases.size(), 3u);
  EXPECT_EQ(c.phases[2].from_scan, 4);
  EXPECT_EQ(c.phases[2].to_scan, 6);
  ASSERT_TRUE(c.phases[0].peaks_hz[0]);
  EXPECT_TRUE(c.phases[0].peaks_hz[0]->empty());
  EXPECT_EQ(*c.phases[2].peaks_hz[0], (std::vector<double>{15.0, 6.54}));
  EXPECT_EQ(*c.phases[2].max_rms[0], 12.0);
  EXPECT_EQ(*c.phases[2].min_rms[0], 1.0);
  EXPECT_FALSE(c.phases[2].max_rms[2]);
  EXPECT_EQ(*c.added_min, 1);
  EXPECT_EQ(*c.redesigned_max, 0);
  EXPECT_EQ(*c.max_applied_sets, 2);
}

TEST(CascadeExpectations, BadBlocksAreOneLineErrors) {
  const std::string head = "name: t\nseed: 1\nexpect:\n  cascade:\n";
  const std::string ph = "    phases:\n      - ";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"    phases: []\n", "s.yaml:5: key 'expect.cascade.phases': expected a non-empty list of phases"},
      {ph + "{peaks_hz: {x: []}}\n", "s.yaml:6: key 'expect.cascade.phases[0].scans': required value missing ([from, to], scan ids)"},
      {ph + "{scans: [3, 2]}\n", "s.yaml:6: key 'expect.cascade.phases[0].scans': expected [from, to]: two scan ids, from <= to"},
      {ph + "{scans: [1, 3]}\n      - {scans: [3, 4]}\n",
       "s.yaml:7: key 'expect.cascade.phases[1].scans': phases must not overlap and be in scan order"},
      {ph + "{scans: [1, 3], peaks_hz: {q: []}}\n", "s.yaml:6: key 'expect.cascade.phases[0].peaks_hz.q': unknown key (axes: x y tz z tx ty)"},
      {ph + "{scans: [1, 3], peaks_hz: {x: 6.5}}\n",
       "s.yaml:6: key 'expect.cascade.phases[0].peaks_hz.x': expected a list of frequencies in Hz ([] for none)"},
      {ph + "{scans: [1, 3], rms: {x: {most: 3}}}\n", "s.yaml:6: key 'expect.cascade.phases[0].rms.x.most': unknown key"},
      {"    events: {added: {max: 1}}\n", "s.yaml:5: key 'expect.cascade.events.added.min': required value missing"},
      {"    events: {added: {min: 1, max: 1}}\n", "s.yaml:5: key 'expect.cascade.events.added.max': unknown key"},
      {"    swaps: 0\n", "s.yaml:5: key 'expect.cascade.swaps': unknown key"},
  };
  for (const auto& [text, want] : cases) EXPECT_EQ(error_of(head + text), want) << text;
}

TEST(CascadeExpectations, EachPhaseIsJudgedOnTheSetItsLastScanRan) {
  const ScenarioExpectations e = parse(kCascade);
  RunFacts f = facts();
  auto checks = evaluate(e, f);
  for (const auto& c : checks) EXPECT_TRUE(c.passed) << c.text;
  // Phase 3: pooled over scans 5 and 6 (set 2; scan 4 ran set 1): sqrt((100 * 100 + 300 * 25) / 400).
  phase_facts(e, f);
  bool seen = false;
  for (const auto& [k, v] : f.phase_figures)
    if (k == "phase3_x_rms") {
      seen = true;
      EXPECT_NEAR(v, std::sqrt((100.0 * 100 + 300.0 * 25) / 400.0), 1e-12);
    }
  EXPECT_TRUE(seen);
}

TEST(CascadeExpectations, EachDeviationFailsItsOwnCheck) {
  const ScenarioExpectations e = parse(kCascade);
  auto failed = [&](const RunFacts& f) {
    std::vector<std::string> out;
    for (const auto& c : evaluate(e, f))
      if (!c.passed) out.push_back(c.text);
    return out;
  };
  {
    RunFacts f = facts();
    f.set_peaks_hz[2][0] = {6.52, 16.0};  // 16 Hz: outside 4 % of 15 Hz
    const auto bad = failed(f);
    ASSERT_EQ(bad.size(), 1u);
    EXPECT_NE(bad[0].find("phase 3 (scans 4..6): x peak filters of set 2 (2 scan(s)) at [6.520, 16.000] Hz"), std::string::npos) << bad[0];
  }
  {
    RunFacts f = facts();
    f.scan_designs = {0, 1, 1, 1, 1, 1};  // the cascade never grew
    const auto bad = failed(f);
    ASSERT_GE(bad.size(), 1u);
    EXPECT_NE(bad[0].find("phase 3"), std::string::npos) << bad[0];
  }
  {
    RunFacts f = facts();
    f.scan_rms[5][0] = 20.0;  // x RMS of phase 3 above 12
    const auto bad = failed(f);
    ASSERT_EQ(bad.size(), 1u);
    EXPECT_NE(bad[0].find("x RMS with set 2"), std::string::npos) << bad[0];
  }
  {
    RunFacts f = facts();
    f.cascade_added = 0;
    f.cascade_redesigned = 1;
    f.scan_designs = {0, 1, 3, 1, 2, 2};
    f.set_peaks_hz[3][0] = {6.52};
    const auto bad = failed(f);
    ASSERT_EQ(bad.size(), 3u);
    EXPECT_NE(bad[0].find("added a peak"), std::string::npos) << bad[0];
    EXPECT_NE(bad[1].find("whole redesign 1 time(s)"), std::string::npos) << bad[1];
    EXPECT_NE(bad[2].find("3 filter set(s) applied"), std::string::npos) << bad[2];
  }
  {
    RunFacts f = facts();
    f.scan_ids = {1, 2, 3};  // the run ended early: phase 3 has no scans
    f.scan_designs = {0, 1, 1};
    const auto bad = failed(f);
    ASSERT_FALSE(bad.empty());
    bool found = false;
    for (const auto& b : bad) found = found || b == "phase 3 (scans 4..6): no scans";
    EXPECT_TRUE(found);
  }
}

TEST(CascadeExpectations, PhaseFiguresAreGoldenAndCompared) {
  const ScenarioExpectations e = parse(kCascade);
  RunFacts f = facts();
  phase_facts(e, f);
  const nlohmann::json g = golden_from_facts(f, "t");
  EXPECT_FALSE(g.contains("x_after"));  // f.changed is false here; see below for a change
  ASSERT_TRUE(g.contains("phase2_x_rms"));
  ASSERT_TRUE(g.contains("phase3_y_rms"));
  EXPECT_DOUBLE_EQ(g["phase2_x_rms"]["value"].get<double>(), 15.0);
  for (const auto& c : compare_golden(g, f, "g.json")) EXPECT_TRUE(c.passed) << c.text;
  RunFacts moved = f;
  for (auto& [k, v] : moved.phase_figures)
    if (k == "phase2_x_rms") v *= 1.05;  // 5 % off: outside the 2 % tolerance
  int fails = 0;
  for (const auto& c : compare_golden(g, moved, "g.json")) fails += !c.passed;
  EXPECT_EQ(fails, 1);
  // A run with a filter change: x_before is golden, x_after (timing-dependent with phases) is not.
  RunFacts c = f;
  c.changed = true;
  c.rms_before[0] = 60.0;
  c.rms_after[0] = 17.0;
  const nlohmann::json gc = golden_from_facts(c, "t");
  EXPECT_TRUE(gc.contains("x_before"));
  EXPECT_FALSE(gc.contains("x_after"));
  RunFacts plain;
  plain.changed = true;
  plain.rms_after[0] = 17.0;
  phase_facts(ScenarioExpectations{}, plain);
  EXPECT_TRUE(golden_from_facts(plain, "t").contains("x_after"));
}

// Every published set counts (issue 20): a design naming x and y, a grown cascade ("x: cascade ..."),
// one that changes only y ("y: cascade ...", "y: omega ..."): four sets, four published. The x filter
// frequency and eq. 29 figure come from the first set naming x, from x's own part of its summary
// (not y's prediction after it, nor a quoted "(not ours; ...): " in the why, nor "tx: omega").
TEST(CascadeExpectations, EveryPublishedSetIsCountedWhateverAxesItChanges) {
  RunFacts f;
  facts_from_logs(
      "designer: published filter set 1 from scan 1 (designed in 0.9 s; why: first complete scan without a filter): "
      "x: omega 41.09 rad/s (6.5396 Hz), rho 1, eta 0.01, alpha 0.2, cascade peaks 6.54, 11.68 Hz, predicted RMS "
      "52.7 -> 7.21 count; y: omega 47.1 rad/s (7.5 Hz), rho 1, eta 0.02, alpha 0.3, predicted RMS 67.3 -> 7.75 count; \n"
      "designer: published filter set 2 from scan 5 (designed in 2 s; why: a new line at 15 Hz in y with filter set 1; "
      "added a peak at 15 Hz): y: cascade peaks 7.5, 15 Hz (from set 1: peak 7.5 Hz)\n"
      "designer: published filter set 3 from scan 9 (designed in 1 s; why: the line of the y peak filter at 15 Hz is "
      "gone; removed the peak at 15 Hz): y: cascade peak 7.5 Hz (from set 2: peaks 7.5, 15 Hz)\n"
      "designer: published filter set 4 from scan 10 (designed in 1 s; why: superseded the running filter set 40 "
      "from 'someone' (not ours; peak 9 Hz on x): measured RMS x 9 count): tx: omega 60 rad/s (9.55 Hz), rho 1, "
      "eta 0.1, alpha 1, predicted RMS 3 -> 2 count; \n",
      "", f);
  EXPECT_EQ(f.designs_published, 4);
  ASSERT_TRUE(f.filter_hz);
  EXPECT_DOUBLE_EQ(*f.filter_hz, 6.5396);
  ASSERT_TRUE(f.predicted_x_with);
  EXPECT_DOUBLE_EQ(*f.predicted_x_with, 7.21);
  EXPECT_EQ(f.cascade_added, 1);
  EXPECT_EQ(f.cascade_removed, 1);
  RunFacts tx_only;
  facts_from_logs("designer: published filter set 4 from scan 10 (designed in 1 s; why: x): tx: omega 60 rad/s "
                  "(9.55 Hz), rho 1, eta 0.1, alpha 1, predicted RMS 3 -> 2 count; \n",
                  "", tx_only);
  EXPECT_EQ(tx_only.designs_published, 1);
  EXPECT_FALSE(tx_only.filter_hz) << "tx: omega is not x's filter";
}

TEST(CascadeExpectations, LogEventsAreCounted) {
  RunFacts f;
  facts_from_logs(
      "designer: published filter set 2 from scan 4 (designed in 0.5 s; why: a new line; added a peak at 15 Hz, "
      "designed with the running filters in the loop (alpha 1 -> 2); eq. 29 RMS x: ...): x: cascade peaks 6.5, 15 Hz\n"
      "designer: published filter set 3 from scan 8 (why: gone; removed the peak at 15 Hz; ...): x: cascade peak 6.5 Hz\n"
      "designer: kept filter set 3 (added a peak at nothing)\n"
      "designer: published filter set 4 from scan 9 (why: ...; added a peak at 9 Hz ...): whole cascade designed again "
      "(10 % better than the grown one): x\n",
      "", f);
  EXPECT_EQ(f.cascade_added, 1);
  EXPECT_EQ(f.cascade_removed, 1);
  EXPECT_EQ(f.cascade_redesigned, 1);
}
