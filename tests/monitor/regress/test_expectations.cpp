// The `expect:` parser (strict, one-line errors naming file, line and key) and the evaluation of
// hand-built run facts: every check is exercised on a passing and a failing case.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include <nlohmann/json.hpp>

#include "tests/support/error_text.h"
#include "monitor/regress/expectations.h"

using namespace scantwin;
using namespace scantwin::monitor;

namespace {

const char* kFull = R"(name: t
seed: 1
control_rate_hz: 10000
design:
  gm_db: 6.0
  pm_deg: 30.0
expect:
  run:
    scans: 4
    after_filter: 2
    timeout_s: 100
    speed: "2.5"
    repeat_disturbance: true
    inject: rogue_filter
  feasible: true
  filter_applied: true
  filter_hz: {value: 6.54, tolerance: 0.02}
  dominant_hz: {value: 6.5}
  filter_near_dominant: 0.1
  region_peaks_hz: {values: [6.54, 7.5, 7.5, 6.54], tolerance: 0.05}
  rms:
    x: {max_ratio: 0.85, max_after: 30}
    tx: {min_ratio: 1.0}
    ty: {max_before: 10, min_before: 1}
  prediction_tolerance: 0.1
  binding: gershgorin
  margins_held: true
  rejected: {min: 1, max: 2, reason: circle}
  samples_lost: 0
  single_design: true
  designer_restarts: 1
)";

std::string error_of(const std::string& yaml) {
  return test::what_of<ExpectError>([&] { parse_scenario_spec(yaml, "s.yaml"); });
}

// A run in which everything went as kFull expects.
RunFacts good_facts() {
  RunFacts f;
  f.launcher_status = 0;
  f.have_report = true;
  f.scans = 4;
  f.scan_designs = {0, 0, 1, 1};
  f.changed = true;
  f.applied_design = 1;
  f.rms_before = {70, 20, 2, 30, 7, 5};
  f.rms_after = {10, 20, 2, 30, 7, 5};
  f.dominant_x_hz = 6.54;
  f.region_peaks_hz = {6.54, 7.5, 7.49, 6.55};
  f.designs_published = 1;
  f.filter_hz = 6.54;
  f.predicted_x_with = 10.5;
  f.rejected = 1;
  f.rejections = {"filter set 900 from 'rogue': x: eq. 20 circle violated"};
  f.circle_worst = -0.3;
  f.gershgorin_worst = -1e-4;
  f.designer_restarts = 1;
  f.designer_frf_receptions = 2;
  return f;
}

bool check_passed(const std::vector<CheckResult>& cs, const std::string& contains) {
  for (const auto& c : cs)
    if (c.text.find(contains) != std::string::npos) return c.passed;
  ADD_FAILURE() << "no check containing '" << contains << "'";
  return false;
}

}  // namespace

TEST(ExpectationParser, ReadsEveryKey) {
  const ScenarioSpec s = parse_scenario_spec(kFull, "s.yaml");
  const ScenarioExpectations& e = s.expect;
  EXPECT_EQ(s.name, "t");
  EXPECT_EQ(e.run.scans, 4);
  EXPECT_EQ(e.run.after_filter, 2);
  EXPECT_DOUBLE_EQ(e.run.timeout_s, 100.0);
  EXPECT_EQ(e.run.speed, "2.5");
  EXPECT_TRUE(e.run.repeat_disturbance);
  EXPECT_EQ(e.run.inject, Injection::rogue_filter);
  EXPECT_EQ(e.feasible, true);
  ASSERT_TRUE(e.filter_hz);
  EXPECT_DOUBLE_EQ(e.filter_hz->value, 6.54);
  EXPECT_DOUBLE_EQ(e.filter_hz->tolerance, 0.02);
  ASSERT_TRUE(e.dominant_hz);
  EXPECT_DOUBLE_EQ(e.dominant_hz->tolerance, 0.03);  // default
  ASSERT_TRUE(e.region_peaks_hz);
  EXPECT_EQ(e.region_peaks_hz->size(), 4u);
  EXPECT_DOUBLE_EQ(e.region_peaks_tolerance, 0.05);
  EXPECT_EQ(e.rms[0].max_ratio, 0.85);
  EXPECT_EQ(e.rms[0].max_after, 30.0);
  EXPECT_FALSE(e.rms[1].max_ratio);
  EXPECT_EQ(e.rms[5].max_before, 10.0);
  EXPECT_EQ(e.rms[4].min_ratio, 1.0);
  EXPECT_FALSE(e.rms[0].min_ratio);
  EXPECT_EQ(e.binding, std::string("gershgorin"));
  ASSERT_TRUE(e.rejected);
  EXPECT_EQ(e.rejected->min, 1);
  EXPECT_EQ(e.rejected->max, 2);
  EXPECT_EQ(e.rejected->reason, "circle");
  EXPECT_EQ(e.samples_lost, 0);
  EXPECT_EQ(e.designer_restarts, 1);
  // The design block is passed on as YAML the designer's loader reads.
  EXPECT_NE(s.design_yaml.find("gm_db: 6"), std::string::npos);
  EXPECT_NE(s.design_yaml.find("pm_deg: 30"), std::string::npos);
}

TEST(ExpectationParser, AbsentBlockGivesDefaults) {
  const ScenarioSpec s = parse_scenario_spec("seed: 1\ncontrol_rate_hz: 10000\n", "s.yaml");
  EXPECT_EQ(s.expect.run.scans, 3);
  EXPECT_EQ(s.expect.run.inject, Injection::none);
  EXPECT_FALSE(s.expect.feasible);
  EXPECT_TRUE(s.design_yaml.empty());
}

TEST(ExpectationParser, UnknownKeysAreOneLineErrorsWithFileLineAndKey) {
  test::expect_errors(error_of, {
      {"seed: 1\nexpect:\n  feasable: true\n", "s.yaml:3: key 'expect.feasable': unknown key"},
      {"seed: 1\nexpect:\n  run:\n    scan: 3\n", "s.yaml:4: key 'expect.run.scan': unknown key"},
      {"seed: 1\nexpect:\n  rms:\n    q: {max_ratio: 1}\n",
       "s.yaml:4: key 'expect.rms.q': unknown key (axes: x y tz z tx ty)"},
      {"seed: 1\nexpect:\n  rms:\n    x: {max_raito: 1}\n", "s.yaml:4: key 'expect.rms.x.max_raito': unknown key"},
      {"seed: 1\nexpect:\n  feasible: true\n  feasible: false\n", "s.yaml:4: key 'expect.feasible': duplicate key"},
  });
}

TEST(ExpectationParser, WrongTypesAndRangesAreOneLineErrors) {
  test::expect_errors(error_of, {
      {"expect:\n  feasible: 3\n", "s.yaml:2: key 'expect.feasible': expected true or false"},
      {"expect:\n  prediction_tolerance: abc\n", "s.yaml:2: key 'expect.prediction_tolerance': expected a number"},
      {"expect:\n  prediction_tolerance: [1]\n", "s.yaml:2: key 'expect.prediction_tolerance': expected a number"},
      {"expect:\n  run:\n    scans: 2.5\n", "s.yaml:3: key 'expect.run.scans': expected an integer"},
      {"expect:\n  run:\n    scans: 0\n", "s.yaml:3: key 'expect.run.scans': out of range [1, 1000]"},
      {"expect:\n  run:\n    inject: kill\n",
       "s.yaml:3: key 'expect.run.inject': expected one of none | designer_sigkill | rogue_filter"},
      {"expect:\n  run:\n    speed: fast\n", "s.yaml:3: key 'expect.run.speed': expected 'max' or a positive number"},
      {"expect:\n  binding: both\n", "s.yaml:2: key 'expect.binding': expected one of circle | gershgorin"},
      {"expect:\n  filter_hz: {tolerance: 0.1}\n", "s.yaml:2: key 'expect.filter_hz.value': required value missing"},
      {"expect:\n  filter_hz: 6.5\n", "s.yaml:2: key 'expect.filter_hz': expected a map"},
      {"expect:\n  region_peaks_hz: {values: [6, x]}\n",
       "s.yaml:2: key 'expect.region_peaks_hz.values': expected a number at index 1"},
      {"expect:\n  rejected: {min: 2, max: 1}\n", "s.yaml:2: key 'expect.rejected.max': must be >= min"},
      {"expect:\n  run: {scans: 2, after_filter: 3}\n", "s.yaml:2: key 'expect.run.after_filter': must be <= scans"},
      {"expect: 3\n", "s.yaml:1: key 'expect': expected a map"},
      {"design: [1]\n", "s.yaml:1: key 'design': expected a map"},
  });
  EXPECT_EQ(error_of("expect:\n  feasible: [\n").rfind("s.yaml:3: YAML syntax error: ", 0), 0u);  // yaml-cpp's words follow
}

TEST(ExpectationEvaluation, EverythingAsExpectedPasses) {
  const ScenarioSpec s = parse_scenario_spec(kFull, "s.yaml");
  const auto checks = evaluate(s.expect, good_facts());
  for (const auto& c : checks) EXPECT_TRUE(c.passed) << c.text;
  EXPECT_TRUE(all_passed(checks));
  EXPECT_GE(checks.size(), 18u);
}

TEST(ExpectationEvaluation, EachDeviationFailsItsOwnCheck) {
  const ScenarioExpectations e = parse_scenario_spec(kFull, "s.yaml").expect;
  struct Case {
    const char* what;
    void (*spoil)(RunFacts&);
    const char* check;
    int failures;  // checks that must fail (the spoilt one and those that depend on it)
  } cases[] = {
      {"launcher failed", [](RunFacts& f) { f.launcher_status = 3; }, "run completed", 1},
      // the launcher's own words are in the check, so the suite's line names the process
      {"unclean stop",
       [](RunFacts& f) {
         f.launcher_status = 5;
         f.launcher_failure = "a process did not stop cleanly: stage_sim killed by signal Segmentation fault";
       },
       "run completed (launcher status 5: a process did not stop cleanly: stage_sim killed by signal Segmentation fault)", 1},
      {"one gap", [](RunFacts& f) { f.sequence_gaps = 1; }, "error chunks lost", 1},
      {"design failed", [](RunFacts& f) { f.designs_failed = 1; }, "design feasible", 1},
      {"no change", [](RunFacts& f) { f.changed = false; }, "filter applied", 4},
      // 6.54 Hz +- 2 %: 6.70 Hz is 2.4 % off
      {"filter off", [](RunFacts& f) { f.filter_hz = 6.70; }, "x filter at", 1},
      {"dominant off", [](RunFacts& f) { f.dominant_x_hz = 7.0; }, "dominant x error frequency", 1},
      {"region 2 off", [](RunFacts& f) { f.region_peaks_hz[1] = 6.54; }, "x peak per region", 1},
      {"missing region", [](RunFacts& f) { f.region_peaks_hz.pop_back(); }, "x peak per region", 1},
      // 29/33 = 0.879 > 0.85
      {"ratio", [](RunFacts& f) { f.rms_after[0] = 29.0; f.rms_before[0] = 33.0; f.predicted_x_with = 29.0; }, "ratio", 1},
      {"max_after", [](RunFacts& f) { f.rms_after[0] = 31.0; f.predicted_x_with = 31.0; }, "x RMS after 31.000 <=", 1},
      {"ty before", [](RunFacts& f) { f.rms_before[5] = 10.5; }, "ty RMS before 10.500 <=", 1},
      {"tx lower", [](RunFacts& f) { f.rms_after[4] = 6.9; }, "tx RMS 7.000 -> 6.900 count (ratio 0.986 >= 1.000)", 1},
      // |10 - 11.2| / 11.2 = 10.7 % > 10 %
      {"prediction", [](RunFacts& f) { f.predicted_x_with = 11.2; }, "eq. 29", 1},
      {"circle binds", [](RunFacts& f) { f.circle_worst = -1e-5; }, "binding constraint", 1},
      {"gershgorin not active", [](RunFacts& f) { f.gershgorin_worst = -0.02; f.circle_worst = -0.3; }, "binding constraint", 1},
      {"margin violated", [](RunFacts& f) { f.gershgorin_worst = 0.01; }, "margins held", 1},
      {"no rejection", [](RunFacts& f) { f.rejected = 0; f.rejections.clear(); }, "rejected by the twin", 1},
      {"3 rejections", [](RunFacts& f) { f.rejected = 3; f.rejections.assign(3, "circle"); }, "rejected by the twin", 1},
      {"other reason", [](RunFacts& f) { f.rejections = {"non-finite omega"}; }, "rejected by the twin", 1},
      {"design changed", [](RunFacts& f) { f.scan_designs = {0, 1, 2, 2}; }, "every scan after", 1},
      {"filter dropped", [](RunFacts& f) { f.scan_designs = {0, 1, 0, 1}; }, "every scan after", 1},
      {"no restart", [](RunFacts& f) { f.designer_restarts = 0; }, "designer restarted", 1},
      {"restarted designer without FRF", [](RunFacts& f) { f.designer_frf_receptions = 1; }, "designer restarted", 1},
  };
  for (const auto& c : cases) {
    RunFacts f = good_facts();
    c.spoil(f);
    const auto checks = evaluate(e, f);
    EXPECT_FALSE(check_passed(checks, c.check)) << c.what;
    EXPECT_FALSE(all_passed(checks)) << c.what;
    int failed = 0;
    for (const auto& x : checks) failed += x.passed ? 0 : 1;
    EXPECT_EQ(failed, c.failures) << c.what;
  }
}

TEST(ExpectationEvaluation, InfeasibleAndUnchangedLoop) {
  const ScenarioExpectations e =
      parse_scenario_spec("expect:\n  feasible: false\n  filter_applied: false\n  rejected: {max: 0}\n", "s.yaml").expect;
  RunFacts f;
  f.launcher_status = 0;
  f.have_report = true;
  f.scans = 3;
  f.scan_designs = {0, 0, 0};
  f.designs_failed = 1;
  f.design_failures = {"x: infeasible: eq. 20 (circle) violated"};
  EXPECT_TRUE(all_passed(evaluate(e, f)));
  RunFacts g = f;
  g.designs_published = 1;  // the designer published one after all
  EXPECT_FALSE(check_passed(evaluate(e, g), "design infeasible"));
  RunFacts h = f;
  h.scan_designs = {0, 0, 5};  // the twin's loop changed
  EXPECT_FALSE(check_passed(evaluate(e, h), "loop unchanged"));
}

// redesign: the velocity_change scenario's block, on facts shaped like its run (set 1 applied at
// scan 3, the velocity changes at scan 4, set 2 runs from scan 6).
TEST(ExpectationEvaluation, RedesignBlock) {
  const ScenarioExpectations e = parse_scenario_spec(
                                     "expect:\n  redesign:\n    applied_designs: {min: 2}\n"
                                     "    last_filter_hz: {value: 8.502, tolerance: 0.03}\n"
                                     "    x_vs_scan: {scan: 4, max_ratio: 0.8}\n",
                                     "s.yaml")
                                     .expect;
  ASSERT_TRUE(e.redesign);
  EXPECT_EQ(e.redesign->min_applied_designs, 2);
  EXPECT_EQ(e.redesign->reference_scan, 4);
  EXPECT_DOUBLE_EQ(e.redesign->max_ratio_vs_scan, 0.8);
  RunFacts f;
  f.launcher_status = 0;
  f.have_report = true;
  f.scans = 8;
  f.scan_ids = {1, 2, 3, 4, 5, 6, 7, 8};
  f.scan_designs = {0, 0, 1, 1, 1, 2, 2, 2};
  f.scan_rms_x = {69, 68, 10, 13.6, 13.7, 9.0, 10.0, 9.5};
  f.scan_samples = {96000, 96000, 96000, 96000, 96000, 96000, 96000, 96000};
  f.last_filter_hz = 8.499;
  EXPECT_TRUE(all_passed(evaluate(e, f)));
  // x with set 2: sqrt(mean(81, 100, 90.25)) = 9.51; / 13.6 = 0.699.
  EXPECT_TRUE(check_passed(evaluate(e, f), "(ratio 0.699 <= 0.800)"));
  RunFacts g = f;
  g.scan_designs = {0, 0, 1, 1, 1, 1, 1, 1};  // the designer never followed
  g.last_filter_hz = 6.54;
  EXPECT_FALSE(check_passed(evaluate(e, g), "filter set(s) applied during the run"));
  EXPECT_FALSE(check_passed(evaluate(e, g), "x filter of the last applied set"));
  RunFacts h = f;
  h.scan_rms_x[6] = 14.0;  // set 2 does not help: sqrt((81 + 196 + 90.25) / 3) / 13.6 = 0.814
  EXPECT_FALSE(check_passed(evaluate(e, h), "x RMS with the last set"));
  RunFacts k = f;
  k.scan_ids = {1, 2, 3, 5, 6, 7, 8, 9};  // scan 4 never completed: no reference
  EXPECT_FALSE(check_passed(evaluate(e, k), "x RMS with the last set"));
  EXPECT_EQ(error_of("expect:\n  redesign:\n    applied_designs: {}\n"),
            "s.yaml:3: key 'expect.redesign.applied_designs.min': required value missing");
  EXPECT_EQ(error_of("expect:\n  redesign:\n    x_vs_scan: {scan: 4}\n"),
            "s.yaml:3: key 'expect.redesign.x_vs_scan.max_ratio': required value missing");
  EXPECT_EQ(error_of("expect:\n  redesign:\n    designs: 2\n"), "s.yaml:3: key 'expect.redesign.designs': unknown key");
}

TEST(ExpectationEvaluation, TooFewScansFails) {
  const ScenarioExpectations e = parse_scenario_spec("expect:\n  run: {scans: 5}\n", "s.yaml").expect;
  RunFacts f;
  f.launcher_status = 0;
  f.have_report = true;
  f.scans = 4;
  EXPECT_FALSE(all_passed(evaluate(e, f)));
  f.scans = 5;
  EXPECT_TRUE(all_passed(evaluate(e, f)));
}

// paper_x_axis's x error has two near-equal lines (6.54 Hz leads in most scans, 7.5 Hz in some): a
// design made from a 7.5 Hz scan is right at 7.5 Hz, though the first scan peaks at 6.54 Hz (CI, a
// secure lossy run designed from scan 14). The filter is compared with the scan it was designed from.
TEST(ExpectationEvaluation, FilterIsComparedWithTheDominantLineOfTheScanItWasDesignedFrom) {
  const ScenarioExpectations e = parse_scenario_spec("expect:\n  filter_near_dominant: 0.1\n", "s.yaml").expect;
  const nlohmann::json report = nlohmann::json::parse(R"({
    "scans": [{"scan_id": 1, "design_id": 0, "dominant_x_hz": 6.547}, {"scan_id": 14, "design_id": 0, "dominant_x_hz": 7.52},
              {"scan_id": 15, "design_id": 1}],
    "changes": [{"from_design": 0, "to_design": 1,
                 "rms_before": {"x": 45, "y": 2, "tz": 3, "z": 4, "tx": 5, "ty": 6},
                 "rms_after": {"x": 11, "y": 2, "tz": 3, "z": 4, "tx": 5, "ty": 6}}],
    "filters": [{"design_id": 1, "based_on_scan": 14,
                 "axes": {"x": {"filters": [{"omega_rad_s": 47.13, "rho": 0.64, "eta": 0.045}],
                                "predicted_rms": {"with": 11.0, "without": 44.5}}}}]})");
  RunFacts f;
  facts_from_report(report, f);
  EXPECT_DOUBLE_EQ(f.dominant_x_hz, 6.547);
  EXPECT_DOUBLE_EQ(f.design_scan_dominant_x_hz, 7.52);
  const auto near = [&] {
    for (const auto& c : evaluate(e, f))
      if (c.text.find("of the dominant x frequency") != std::string::npos) return c;
    throw std::runtime_error("no filter_near_dominant check");
  };
  EXPECT_TRUE(near().passed) << near().text;  // 7.501 Hz vs 7.52 Hz (6.547 Hz would be 14.6 % off)
  EXPECT_NE(near().text.find("(of the scan designed from)"), std::string::npos) << near().text;
  f.design_scan_dominant_x_hz = 6.2;  // the scan designed from peaked elsewhere: 21 % off
  EXPECT_FALSE(near().passed) << near().text;
  f.design_scan_dominant_x_hz = 0.0;  // that scan not in the record: the first unfiltered scan's
  EXPECT_FALSE(near().passed) << near().text;
}

TEST(RunFactsFromFiles, ReportAndLogs) {
  const nlohmann::json report = nlohmann::json::parse(R"({
    "scans": [{"scan_id": 1, "design_id": 0, "dominant_x_hz": 6.55}, {"scan_id": 2, "design_id": 0, "dominant_x_hz": 6.5},
              {"scan_id": 3, "design_id": 4}],
    "changes": [{"from_design": 0, "to_design": 4,
                 "rms_before": {"x": 70, "y": 2, "tz": 3, "z": 4, "tx": 5, "ty": 6},
                 "rms_after": {"x": 10, "y": 2.5, "tz": 3, "z": 4, "tx": 5, "ty": 6.5}}],
    "filters": [{"design_id": 3, "designer": "rogue", "axes": {"x": {"filters": [{"omega_rad_s": 90.0, "rho": 1, "eta": 0.1}],
                                                                    "predicted_rms": {"with": 0, "without": 0}}}},
                {"design_id": 4, "axes": {"x": {"filters": [{"omega_rad_s": 47.12388980384690, "rho": 1, "eta": 0.01}],
                                                 "predicted_rms": {"with": 11.0, "without": 70.1}}}}],
    "stream": {"sequence_gaps": 2, "reader_lost_samples": 3}})");
  RunFacts f;
  facts_from_report(report, f);
  EXPECT_TRUE(f.have_report);
  EXPECT_EQ(f.scans, 3);
  EXPECT_EQ(f.scan_designs, (std::vector<unsigned>{0, 0, 4}));
  EXPECT_TRUE(f.changed);
  EXPECT_EQ(f.applied_design, 4u);
  EXPECT_DOUBLE_EQ(f.rms_before[0], 70.0);
  EXPECT_DOUBLE_EQ(f.rms_after[5], 6.5);
  EXPECT_DOUBLE_EQ(f.dominant_x_hz, 6.55);  // the first unfiltered scan
  ASSERT_TRUE(f.filter_hz);
  EXPECT_NEAR(*f.filter_hz, 7.5, 1e-12);  // 15 pi rad/s: the applied set 4, not the rogue's 3
  EXPECT_EQ(f.predicted_x_with, 11.0);
  EXPECT_EQ(f.sequence_gaps, 2);
  EXPECT_EQ(f.lost_samples, 3);

  RunFacts g;
  facts_from_logs(
      "designer: starting\n"
      "designer: received FRF 1 ('paper_x_axis', 1000 points, measured)\n"
      "designer: published filter set 1 from scan 1 (designed in 4.54 s): x: omega 41.09 rad/s (6.5396 Hz), rho 1, eta "
      "0.0035197, alpha 0.18054, predicted RMS 69.335 -> 10.979 count; \n"
      "regress supervisor: designer pid 12 killed with SIGKILL after its first filter set\n"
      "regress supervisor: designer restarted (pid 13)\n"
      "designer: design from scan 7 failed: x: infeasible: no filter\n",
      "stage_sim: scan 1 done\nstage_sim: rejected filter set 900 from 'regress_rogue': circle\nstage_sim: rejected x\n", g);
  EXPECT_EQ(g.designs_published, 1);
  ASSERT_TRUE(g.filter_hz);
  EXPECT_DOUBLE_EQ(*g.filter_hz, 6.5396);
  EXPECT_EQ(g.predicted_x_with, 10.979);
  EXPECT_EQ(g.designs_failed, 1);
  EXPECT_EQ(g.design_failures.front(), "x: infeasible: no filter");
  EXPECT_EQ(g.designer_restarts, 1);
  EXPECT_EQ(g.designer_frf_receptions, 1);
  EXPECT_EQ(g.rejected, 2);
  EXPECT_EQ(g.rejections.front(), "filter set 900 from 'regress_rogue': circle");
}

// Golden figures: written from the facts, compared with their own tolerances; a malformed golden
// file is a failed check naming it, never a crash.
TEST(GoldenFigures, RoundTripAndTolerances) {
  RunFacts f = good_facts();  // x 70 -> 10, filter 6.54 Hz, eq. 29 10.5
  const nlohmann::json g = golden_from_facts(f, "t");
  EXPECT_EQ(g["scenario"], "t");
  EXPECT_DOUBLE_EQ(g["x_before"]["value"].get<double>(), 70.0);
  EXPECT_DOUBLE_EQ(g["x_after"]["tolerance"].get<double>(), 0.02);
  const auto same = compare_golden(g, f, "g.json");
  ASSERT_EQ(same.size(), 4u);
  EXPECT_TRUE(all_passed(same));
  RunFacts drift = f;
  drift.rms_after[0] = 10.25;  // +2.5 % > 2 %
  EXPECT_FALSE(check_passed(compare_golden(g, drift, "g.json"), "golden x_after"));
  EXPECT_TRUE(check_passed(compare_golden(g, drift, "g.json"), "golden x_before"));
  drift = f;
  drift.filter_hz = 6.54 * 1.006;  // 0.6 % > 0.5 %
  EXPECT_FALSE(check_passed(compare_golden(g, drift, "g.json"), "golden filter_hz"));
  drift = f;
  drift.changed = false;  // the run no longer applies a filter: the RMS figures are missing
  EXPECT_FALSE(check_passed(compare_golden(g, drift, "g.json"), "golden x_after"));
  RunFacts none = f;
  none.changed = false;
  none.filter_hz.reset();
  none.predicted_x_with.reset();
  EXPECT_FALSE(golden_from_facts(none, "t").contains("x_after"));
  const auto bad = compare_golden(nlohmann::json::array(), f, "g.json");
  ASSERT_EQ(bad.size(), 1u);
  EXPECT_FALSE(bad[0].passed);
  EXPECT_NE(bad[0].text.find("g.json"), std::string::npos);
  nlohmann::json broken = g;
  broken["x_after"] = {{"value", "ten"}};
  EXPECT_FALSE(check_passed(compare_golden(broken, f, "g.json"), "golden 'x_after'"));
}
