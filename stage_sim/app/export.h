// `stage_sim export`: the offline data set of one scenario, in the files of
// shared/spec/data-formats.md, produced from the twin as on a real machine:
//   plant.csv        the MEASURED 6x6 FRF (closed-loop multisine experiment, twin/identification.h)
//   plant_model.csv  the analytic FRF of the discretized model on the same grid (ground truth)
//   controller.csv   the realized discrete controller C(e^{j w Ts}) on the same grid
//   errors.csv       one scan without a peak filter, per region, at the record rate (count)
//   scenario.resolved.yaml  the fully resolved scenario
// Files are written to a temporary directory next to DIR and moved into DIR only after every step
// succeeded, so a failed run leaves no partial output.
#pragma once

#include <string>

#include "twin/closed_loop.h"
#include "twin/identification.h"
#include "twin/scenario.h"

namespace scantwin::stage_sim {

struct ExportOptions {
  std::string scenario_file;  // YAML (stage_sim/scenario/scenario_yaml.h)
  std::string out_dir;        // created if missing
  bool progress = true;       // progress lines on stderr
  void validate() const;      // throws std::invalid_argument
};

struct ExportSummary {
  std::string out_dir;
  double identification_wall_s = 0.0, identification_simulated_s = 0.0;
  double scan_wall_s = 0.0, scan_simulated_s = 0.0;
  Vec6 rms_count = Vec6::Zero();
  double min_diag_coherence = 0.0;  // over the grid, diagonal terms
};

// Runs identification + scan for a loaded scenario and writes the files into out_dir.
ExportSummary export_scenario(const twin::Scenario& scenario, const std::string& out_dir, bool progress,
                              const std::string& scenario_source = "");
// Loads options.scenario_file (ScenarioError on a bad file) and calls export_scenario.
ExportSummary run_export(const ExportOptions& options);

}  // namespace scantwin::stage_sim
