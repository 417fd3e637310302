// Strict YAML form of a twin scenario (twin/scenario.h).
//
// Strict: an unknown key, a wrong type, a missing required value or an unphysical / out-of-range
// value throws ScenarioError whose what() is ONE line
//     FILE:LINE: key 'a.b.c': problem
// Required keys: seed, control_rate_hz. Everything else has the default of twin::default_scenario()
// (the controller's defaults are derived from the loaded plant with default_controller_for(), then
// per-axis overrides apply). The plant's and controller's sample period is 1 / control_rate_hz.
#pragma once

#include <stdexcept>
#include <string>

#include "twin/scenario.h"

namespace scantwin::stage_sim {

class ScenarioError : public std::invalid_argument {
 public:
  explicit ScenarioError(const std::string& one_line) : std::invalid_argument(one_line) {}
};

// Parses YAML text; `name` (the file name) is used in messages.
twin::Scenario parse_scenario_yaml(const std::string& text, const std::string& name);
// Reads and parses a file (ScenarioError "FILE:0: cannot open" when unreadable).
twin::Scenario load_scenario_file(const std::string& path);

// The fully resolved scenario (every value, with unit comments) as YAML text; parse_scenario_yaml()
// of this text gives back the same scenario.
std::string resolved_scenario_yaml(const twin::Scenario& s);
// Writes resolved_scenario_yaml() to `path` atomically (io::write_file_atomically).
void write_resolved_scenario(const std::string& path, const twin::Scenario& s);

}  // namespace scantwin::stage_sim
