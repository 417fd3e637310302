// One complete twin scenario: plant, fixed controller, disturbances, scan, rates, seed and the
// identification experiment. Pure data + validation (no I/O; the YAML form lives in
// stage_sim/scenario_yaml.h).
#pragma once

#include <cstdint>
#include <string>

#include "twin/controller.h"
#include "twin/disturbances.h"
#include "twin/identification.h"
#include "twin/plant.h"
#include "twin/scan.h"

namespace scantwin::twin {

struct Scenario {
  std::string name = "paper_x_axis";
  std::uint64_t seed = 20240613;
  double control_rate_hz = 10000.0;  // servo rate (paper-class stage: 10 kHz)
  double record_rate_hz = 2000.0;    // errors.csv rate; control_rate_hz / record_rate_hz must be an integer
  PlantParams plant = PlantParams::defaults();
  ControllerParams controller = default_controller_for(PlantParams::defaults());
  DisturbanceParams disturbances = default_disturbances();
  ScanParams scan;
  IdentificationParams identification;

  // The paper-like disturbance defaults (documented in disturbances.h and scenarios/paper_x_axis.yaml).
  static DisturbanceParams default_disturbances();
  // Consistency of the parts (rates vs plant/controller sample period, decimation integer, ...);
  // throws std::invalid_argument with the dotted field name.
  void validate() const;
  double control_period_s() const { return 1.0 / control_rate_hz; }
  int record_decimation() const;  // control_rate_hz / record_rate_hz (validated integer)
};

// The default (paper-like) scenario: the same values as scenarios/paper_x_axis.yaml.
Scenario default_scenario();

}  // namespace scantwin::twin
