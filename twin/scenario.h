// One complete twin scenario: plant, fixed controller, disturbances, scan, rates, seed and the
// identification experiment. Pure data + validation (no I/O; the YAML form lives in
// stage_sim/scenario/scenario_yaml.h).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "twin/controller.h"
#include "twin/disturbance_schedule.h"
#include "twin/disturbances.h"
#include "twin/identification.h"
#include "twin/margins.h"
#include "twin/plant.h"
#include "twin/scan.h"

namespace scantwin::twin {

// How the twin runs as a machine (stage_sim serve), not its physics.
struct OperationParams {
  // A received filter set is applied only if the closed loop on the twin's own FRF keeps these
  // margins: circle condition of eqs. 14-15 (and the Gershgorin condition, eq. 21, with them).
  MarginSpec safety;
  // Probation of an applied set (issue 19): the twin watches the first `scans` scans with it and
  // takes it back (to the set before) when the RMS of any axis rose against the scan before by more
  // than max_rms_rise (relative) plus rms_floor_count (so that a near-zero axis does not trip on
  // noise), or the RMS control effort of any axis exceeds max_control_rms (N or N m; 0: not
  // checked). scans = 0: no probation.
  struct Probation {
    int scans = 1;
    double max_rms_rise = 1.0;     // relative: 1.0 = the RMS doubled
    double rms_floor_count = 1.0;  // count
    double max_control_rms = 0.0;  // N, N m; 0: not checked
  };
  Probation probation;
  // Scan-velocity changes during a run: scans with id >= from_scan run at velocity_m_s (the
  // cogging line moves to v / pitch). Sorted by from_scan, from_scan >= 2.
  struct VelocityStep {
    int from_scan = 2;
    double velocity_m_s = 0.1;
  };
  std::vector<VelocityStep> velocity_schedule;
  // Lines that appear or disappear during a run (twin/disturbance_schedule.h).
  std::vector<LineStep> line_schedule;
  // Scan velocity of scan `scan_id` (1-based) given the scenario's base velocity.
  double velocity_for_scan(int scan_id, double base_velocity_m_s) const {
    double v = base_velocity_m_s;
    for (const auto& s : velocity_schedule)
      if (scan_id >= s.from_scan) v = s.velocity_m_s;
    return v;
  }
};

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
  OperationParams operation;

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
