// Strict scenario YAML (stage_sim/scenario/scenario_yaml.h): every kind of bad input gives its one-line
// message; the resolved form round-trips; scenarios/paper_x_axis.yaml is the default scenario.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "tests/support/error_text.h"
#include "stage_sim/scenario/scenario_yaml.h"

using namespace scantwin;
using namespace scantwin::stage_sim;

namespace {
std::string error_of(const std::string& yaml) {
  return test::what_of<ScenarioError>([&] { parse_scenario_yaml(yaml, "s.yaml"); }, "(no error)");
}
const char* kMinimal = "seed: 1\ncontrol_rate_hz: 10000\n";
// The error of kMinimal followed by `rest`.
std::string error_after_minimal(const std::string& rest) { return error_of(kMinimal + rest); }
}  // namespace

TEST(ScenarioYaml, MinimalFileGivesTheDefaults) {
  const twin::Scenario s = parse_scenario_yaml(kMinimal, "s.yaml");
  twin::Scenario d = twin::default_scenario();
  d.seed = 1;
  EXPECT_EQ(resolved_scenario_yaml(s), resolved_scenario_yaml(d));
}

TEST(ScenarioYaml, UnknownKey) {
  test::expect_errors(error_after_minimal, {
      {"plant:\n  mass_x_kgg: 700\n", "s.yaml:4: key 'plant.mass_x_kgg': unknown key"},
      {"colour: red\n", "s.yaml:3: key 'colour': unknown key"},
  });
}

TEST(ScenarioYaml, DuplicateKey) {
  EXPECT_EQ(error_of(std::string(kMinimal) + "scan:\n  regions: 2\n  regions: 3\n"),
            "s.yaml:5: key 'scan.regions': duplicate key");
}

TEST(ScenarioYaml, WrongType) {
  test::expect_errors(error_after_minimal, {
      {"scan:\n  velocity_m_s: fast\n", "s.yaml:4: key 'scan.velocity_m_s': expected a number, got 'fast'"},
      {"scan:\n  regions: 2.5\n", "s.yaml:4: key 'scan.regions': expected an integer, got '2.5'"},
      {"plant: 3\n", "s.yaml:3: key 'plant': expected a map"},
      {"disturbances:\n  cogging:\n    coupling: [1, 2]\n",
       "s.yaml:5: key 'disturbances.cogging.coupling': expected a list of 6 numbers"},
      {"disturbances:\n  sensor:\n    quantize: maybe\n",
       "s.yaml:5: key 'disturbances.sensor.quantize': expected true or false, got 'maybe'"},
  });
}

TEST(ScenarioYaml, MissingRequired) {
  test::expect_errors(error_of, {
      {"control_rate_hz: 10000\n", "s.yaml:1: key 'seed': required value missing"},
      {"seed: 3\n", "s.yaml:1: key 'control_rate_hz': required value missing"},
  });
  EXPECT_EQ(error_of(std::string(kMinimal) + "ground_is_here: 1\n").find("unknown key") != std::string::npos, true);
  test::expect_errors(error_after_minimal, {
      {"disturbances:\n  ground:\n    floor_modes:\n      - {freq_hz: 12}\n",
       "s.yaml:6: key 'disturbances.ground.floor_modes[0].damping': required value missing"},
      {"scan:\n  velocity_m_s:\n", "s.yaml:4: key 'scan.velocity_m_s': value missing"},
  });
}

TEST(ScenarioYaml, UnphysicalValues) {
  test::expect_errors(error_after_minimal, {
      {"plant:\n  mass_x_kg: -700\n", "s.yaml:4: key 'plant.mass_x_kg': must be > 0 (got -700)"},
      {"plant:\n  modes:\n    - {freq_hz: 150, damping: 1.5, modal_gain: 0.001}\n",
       "s.yaml:5: key 'plant.modes[0].damping': must be in [0, 1] (got 1.5)"},
      {"controller:\n  x:\n    notch_depth: 2\n",
       "s.yaml:5: key 'controller.x.notch_depth': must be in (0, 1] (got 2)"},
      {"scan:\n  regions: 0\n", "s.yaml:4: key 'scan.regions': must be in 1..64 (got 0)"},
  });
  test::expect_errors(error_of, {
      {"seed: 1\ncontrol_rate_hz: 50\n", "s.yaml:2: key 'control_rate_hz': must be in [100, 1000000] (got 50)"},
      {"seed: -1\ncontrol_rate_hz: 10000\n", "s.yaml:1: key 'seed': expected a non-negative integer"},
  });
}

TEST(ScenarioYaml, InconsistentCombinationIsOneLine) {
  const std::string e = error_of(std::string(kMinimal) + "record_rate_hz: 3000\n");
  // The line of the key the cross-field check names (record_rate_hz is on line 3), not 0.
  EXPECT_EQ(e.rfind("s.yaml:3: inconsistent scenario: scenario.record_rate_hz: ", 0), 0u) << e;
  EXPECT_EQ(e.find('\n'), std::string::npos);
}

TEST(ScenarioYaml, SyntaxErrorAndMissingFile) {
  EXPECT_EQ(error_of("seed: [1,\n").rfind("s.yaml:", 0), 0u);
  try {
    load_scenario_file("/nonexistent/x.yaml");
    FAIL();
  } catch (const ScenarioError& e) {
    EXPECT_STREQ(e.what(), "/nonexistent/x.yaml:0: cannot open file for reading: No such file or directory");
  }
}

TEST(ScenarioYaml, ResolvedFormRoundTrips) {
  twin::Scenario s = twin::default_scenario();
  s.seed = 77;
  s.scan.region_duration_s = 3.25;
  s.disturbances.cogging.coupling[1] = 0.123456789012345;
  s.controller.axis[0].bandwidth_hz = 33.3;
  const std::string y = resolved_scenario_yaml(s);
  const twin::Scenario r = parse_scenario_yaml(y, "resolved.yaml");
  EXPECT_EQ(resolved_scenario_yaml(r), y);
  EXPECT_EQ(r.disturbances.cogging.coupling[1], 0.123456789012345);
  EXPECT_EQ(r.controller.axis[0].bandwidth_hz, 33.3);
  EXPECT_EQ(r.plant.modes.size(), s.plant.modes.size());
}

TEST(ScenarioYaml, PaperScenarioFileIsTheDefaultScenario) {
  const twin::Scenario s = load_scenario_file(std::string(SCANTWIN_SOURCE_DIR) + "/scenarios/paper_x_axis.yaml");
  EXPECT_EQ(resolved_scenario_yaml(s), resolved_scenario_yaml(twin::default_scenario()));
}

// operation: (twin/scenario.h OperationParams): the margins stage_sim enforces and the
// scan-velocity schedule of a run.
TEST(ScenarioYaml, OperationSafetyAndVelocitySchedule) {
  const twin::Scenario d = parse_scenario_yaml(kMinimal, "s.yaml");
  EXPECT_EQ(d.operation.safety.gm_db, 4.0);
  EXPECT_EQ(d.operation.safety.pm_deg, 20.0);
  EXPECT_TRUE(d.operation.velocity_schedule.empty());
  EXPECT_EQ(d.operation.velocity_for_scan(7, 0.1), 0.1);

  const twin::Scenario s = parse_scenario_yaml(
      std::string(kMinimal) +
          "operation:\n  safety: {gm_db: 6, pm_deg: 35}\n  velocity_schedule:\n"
          "    - {from_scan: 4, velocity_m_s: 0.13}\n    - {from_scan: 9, velocity_m_s: 0.05}\n",
      "s.yaml");
  EXPECT_EQ(s.operation.safety.gm_db, 6.0);
  EXPECT_EQ(s.operation.safety.pm_deg, 35.0);
  ASSERT_EQ(s.operation.velocity_schedule.size(), 2u);
  const double base = s.scan.velocity_m_s;
  EXPECT_EQ(s.operation.velocity_for_scan(1, base), base);
  EXPECT_EQ(s.operation.velocity_for_scan(3, base), base);
  EXPECT_EQ(s.operation.velocity_for_scan(4, base), 0.13);
  EXPECT_EQ(s.operation.velocity_for_scan(8, base), 0.13);
  EXPECT_EQ(s.operation.velocity_for_scan(9, base), 0.05);
  EXPECT_EQ(s.operation.velocity_for_scan(100, base), 0.05);
  // The resolved form keeps them.
  const twin::Scenario back = parse_scenario_yaml(resolved_scenario_yaml(s), "r.yaml");
  EXPECT_EQ(resolved_scenario_yaml(back), resolved_scenario_yaml(s));
  EXPECT_EQ(back.operation.velocity_schedule.size(), 2u);

  EXPECT_EQ(error_of(std::string(kMinimal) + "operation:\n  safety: {gm_db: 0}\n"),
            "s.yaml:4: key 'operation.safety.gm_db': must be in (0, 40] (got 0)");
  EXPECT_EQ(error_of(std::string(kMinimal) + "operation:\n  safety: {pm_deg: 90}\n"),
            "s.yaml:4: key 'operation.safety.pm_deg': must be in (0, 90) (got 90)");
  EXPECT_EQ(error_of(std::string(kMinimal) + "operation:\n  velocity_schedule:\n    - {from_scan: 1, velocity_m_s: 0.1}\n"),
            "s.yaml:5: key 'operation.velocity_schedule[0].from_scan': must be in 2..1000000 (got 1)");
  EXPECT_EQ(error_of(std::string(kMinimal) + "operation:\n  velocity_schedule:\n    - {from_scan: 3}\n"),
            "s.yaml:5: key 'operation.velocity_schedule[0].velocity_m_s': required value missing");
  const std::string order = error_of(std::string(kMinimal) +
                                     "operation:\n  velocity_schedule:\n    - {from_scan: 5, velocity_m_s: 0.1}\n"
                                     "    - {from_scan: 5, velocity_m_s: 0.2}\n");
  EXPECT_EQ(order.rfind("s.yaml:6: inconsistent scenario: ", 0), 0u) << order;  // the second item's line
  EXPECT_NE(order.find("operation.velocity_schedule[1].from_scan"), std::string::npos) << order;
  EXPECT_EQ(error_of(std::string(kMinimal) + "operation:\n  speed: 3\n"), "s.yaml:4: key 'operation.speed': unknown key");
}
