// The data files' types as MATLAB variables (shared by run.mat and design.mat; names and units in
// docs/data-formats.md "MAT files").
#pragma once

#include <string>

#include "twin/frequency_response.h"
#include "twin/io/data_files.h"
#include "twin/io/mat/mat_file.h"
#include "twin/scan_record.h"

namespace scantwin::io::mat {

// {'x','y','tz','z','tx','ty'}: the axis order of every 6-vector and 6 x 6 matrix.
Var axes_var();
// freq_hz, N x 1 (Hz)
Var freq_var(const std::vector<double>& freq_hz);
// P: 6 x 6 x N complex, P(out, in, k), count per N or N m
Var plant_var(const std::string& name, const PlantFrf& plant);
// C: 6 x N complex, C(axis, k) (the diagonal controller), N or N m per count
Var controller_var(const std::string& name, const ControllerFrf& controller);
// d: 6 x N, |d(axis, k)|, count
Var disturbance_var(const std::string& name, const DisturbanceSpectrum& d);
// struct: region (n x 1), t_s (n x 1, s), e (n x 6, count; columns in axes order), regions (R x 1),
// sample_period_s (R x 1, s), metadata (struct of the file's `# key: value` lines)
Var errors_var(const std::string& name, const ScanRecord& record, const Metadata& metadata = {});
// struct of the `# key: value` lines
Var metadata_var(const std::string& name, const Metadata& metadata);

}  // namespace scantwin::io::mat
