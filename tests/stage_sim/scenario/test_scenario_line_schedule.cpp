// operation.line_schedule (twin/disturbance_schedule.h): read, written back by the resolved form,
// and every bad step a one-line error naming its key and line.
#include <gtest/gtest.h>

#include <string>

#include "tests/support/error_text.h"
#include "stage_sim/scenario/scenario_yaml.h"

using namespace scantwin;
using namespace scantwin::stage_sim;

namespace {
std::string error_of(const std::string& yaml) {
  return test::what_of<ScenarioError>([&] { parse_scenario_yaml(yaml, "s.yaml"); }, "(no error)");
}
const std::string kHead = "seed: 1\ncontrol_rate_hz: 10000\noperation:\n  line_schedule:\n";
}  // namespace

TEST(ScenarioLineSchedule, ReadAndWrittenBack) {
  const twin::Scenario s = parse_scenario_yaml(
      kHead + "    - {from_scan: 5, line: beam_mode, amplitude_N: 1.0}\n    - {from_scan: 12, line: cogging, amplitude_N: 0}\n",
      "s.yaml");
  ASSERT_EQ(s.operation.line_schedule.size(), 2u);
  EXPECT_EQ(s.operation.line_schedule[0].from_scan, 5);
  EXPECT_EQ(s.operation.line_schedule[0].line, "beam_mode");
  EXPECT_EQ(s.operation.line_schedule[0].amplitude_N, 1.0);
  EXPECT_EQ(s.operation.line_schedule[1].line, "cogging");
  const twin::Scenario back = parse_scenario_yaml(resolved_scenario_yaml(s), "r.yaml");
  ASSERT_EQ(back.operation.line_schedule.size(), 2u);
  EXPECT_EQ(back.operation.line_schedule[1].from_scan, 12);
  EXPECT_EQ(back.operation.line_schedule[1].line, "cogging");
  EXPECT_EQ(back.operation.line_schedule[1].amplitude_N, 0.0);
  EXPECT_TRUE(parse_scenario_yaml("seed: 1\ncontrol_rate_hz: 10000\n", "s.yaml").operation.line_schedule.empty());
}

TEST(ScenarioLineSchedule, BadStepsAreOneLineErrors) {
  EXPECT_EQ(error_of(kHead + "    - {from_scan: 1, line: cogging, amplitude_N: 0}\n"),
            "s.yaml:5: key 'operation.line_schedule[0].from_scan': must be in 2..1000000 (got 1)");
  EXPECT_EQ(error_of(kHead + "    - {from_scan: 3, line: cogging}\n"),
            "s.yaml:5: key 'operation.line_schedule[0].amplitude_N': required value missing");
  const std::string unknown = error_of(kHead + "    - {from_scan: 3, line: ground, amplitude_N: 1}\n");
  EXPECT_NE(unknown.find("operation.line_schedule[0].line: must be cogging or beam_mode (got 'ground')"),
            std::string::npos)
      << unknown;
  const std::string missing = error_of(kHead + "    - {from_scan: 3, amplitude_N: 1}\n");
  EXPECT_NE(missing.find("operation.line_schedule[0].line: must be cogging or beam_mode (got '')"), std::string::npos)
      << missing;
  const std::string order =
      error_of(kHead + "    - {from_scan: 6, line: cogging, amplitude_N: 0}\n    - {from_scan: 4, line: cogging, amplitude_N: 1}\n");
  EXPECT_NE(order.find("operation.line_schedule[1].from_scan: must be >= 2 and not decreasing"), std::string::npos) << order;
  EXPECT_EQ(error_of(kHead + "    - {from_scan: 3, line: cogging, amplitude_N: 1, freq_hz: 3}\n"),
            "s.yaml:5: key 'operation.line_schedule[0].freq_hz': unknown key");
}
