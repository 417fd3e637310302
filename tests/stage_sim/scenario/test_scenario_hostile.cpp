// The scenario loader on issue 19's hostile inputs: one line naming the file and line.
#include <gtest/gtest.h>

#include <string>

#include "stage_sim/scenario/scenario_yaml.h"

using scantwin::stage_sim::parse_scenario_yaml;
using scantwin::stage_sim::ScenarioError;

namespace {
std::string error_of(const std::string& yaml) {
  try {
    parse_scenario_yaml(yaml, "s.yaml");
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "(no error)";
}
const char* kMinimal = "seed: 1\ncontrol_rate_hz: 10000\n";
}  // namespace

TEST(ScenarioHostile, SecondDocumentRefused) {
  EXPECT_EQ(error_of(std::string(kMinimal) + "---\nseed: 2\n").rfind("s.yaml:4: a second YAML document", 0), 0u)
      << error_of(std::string(kMinimal) + "---\nseed: 2\n");
}

TEST(ScenarioHostile, DeepNestingSaysSo) {
  std::string deep = std::string(kMinimal) + "scan: ";
  for (int i = 0; i < 5000; ++i) deep += "[";
  const std::string e = error_of(deep);
  EXPECT_EQ(e.rfind("s.yaml:3: YAML nesting deeper than", 0), 0u) << e;
}

TEST(ScenarioHostile, SizesBoundedBeforeSimulating) {
  const std::string id = error_of("seed: 1\ncontrol_rate_hz: 1000000\nrecord_rate_hz: 1000000\nidentification:\n"
                                  "  f_hi_hz: 400000\n  period_s: 600\n");
  EXPECT_EQ(id.rfind("s.yaml:6: key 'identification.period_s': ", 0), 0u) << id;
  const std::string scan = error_of("seed: 1\ncontrol_rate_hz: 10000\nrecord_rate_hz: 10000\nscan:\n  regions: 64\n"
                                    "  region_duration_s: 3600\n");
  EXPECT_EQ(scan.rfind("s.yaml:6: key 'scan.region_duration_s': ", 0), 0u) << scan;
  // The defaults (the paper's scan) are far inside both bounds.
  EXPECT_EQ(error_of(kMinimal), "(no error)");
}

// Found by tests/fuzz (fuzz_design_yaml): yaml-cpp 0.7's LoadAll looped forever on a leading ','.
TEST(ScenarioHostile, LeadingCommaIsASyntaxErrorNotAHang) {
  EXPECT_EQ(error_of(",gm_db: 4o:_dz h\n2"), "s.yaml:1: YAML syntax error: unexpected character at the start of a node");
  EXPECT_EQ(error_of(","), "s.yaml:1: YAML syntax error: unexpected character at the start of a node");
}

// Found by fuzz_scenario_yaml: the controller's defaults are derived from the plant as read, and that
// validates the plant; its std::invalid_argument escaped the loader (the CLI said "internal error",
// the harness aborted). Now it is a ScenarioError naming the file, a line and the field.
TEST(ScenarioHostile, PlantInconsistencyFoundWhileDerivingTheControllerIsAScenarioError) {
  const std::string e = error_of("seed: 1\ncontrol_rate_hz: 100\n");
  EXPECT_EQ(e.rfind("s.yaml:", 0), 0u) << e;
  EXPECT_NE(e.find("inconsistent scenario: PlantParams."), std::string::npos) << e;
}
