// libFuzzer harness: the scenario YAML loader (stage_sim/scenario parse_scenario_yaml) on arbitrary
// bytes; a bad file must be ScenarioError. An accepted scenario validates and its resolved form
// parses back to the same resolved form.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "stage_sim/scenario/scenario_yaml.h"

namespace ss = scantwin::stage_sim;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  scantwin::twin::Scenario s;
  try {
    s = ss::parse_scenario_yaml(text, "scenario.yaml");
  } catch (const ss::ScenarioError&) {
    return 0;
  }
  s.validate();
  const std::string resolved = ss::resolved_scenario_yaml(s);
  if (ss::resolved_scenario_yaml(ss::parse_scenario_yaml(resolved, "resolved.yaml")) != resolved) std::abort();
  return 0;
}
