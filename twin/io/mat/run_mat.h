// run.mat: everything a run recorded, in one MAT v7.3 file (docs/data-formats.md "run.mat").
// Built at the end of `twin run` from the files of the monitor's report folder, so it holds exactly
// what those files hold (the CSVs' numbers, as printed there).
#pragma once

#include <string>

namespace scantwin::io::mat {

struct RunMatResult {
  bool written = false;
  std::string message;  // what was written, or one line saying why not
};

// Writes `out_path` from `report_dir` (plant.csv, controller.csv, errors_before.csv, errors_after.csv,
// filter.json, filters.csv, rms_scans.csv, rms_before_after.csv, events.csv, rejected.csv, report.json;
// a missing design file is left out, a missing table is an empty struct). `title`: the run's name.
// Never throws: a malformed input is a message (the run's other results stand).
RunMatResult write_run_mat(const std::string& report_dir, const std::string& out_path, const std::string& title);

}  // namespace scantwin::io::mat
