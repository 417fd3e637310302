// filter.json's cascade (issue 20, docs/data-formats.md "Design result filter.json"), read strictly:
// the reader that agrees with the designer's writer (result_json.h cascade_sections_json) and the
// monitor's (monitor/node cascade_json): every axis' sections in series and, where the design result
// has it, how the cascade was reached (cascade_design.<axis>.stages: alpha per added section).
#pragma once

#include <map>
#include <string>
#include <vector>

#include "designer/core/cascade.h"
#include "designer/core/filter_section.h"
#include "twin/io/data_files.h"

namespace scantwin::designer {

struct FilterFileCascade {
  Cascade sections;                 // in series; sections[0] the single-filter keys' peak on the file's axis
  std::vector<CascadeStage> stages;  // cascade_design.<axis>.stages (empty where the file has none)
  double alpha_single = 0.0;        // cascade_design.<axis>.alpha_single (0: not in the file)
  double alpha = 0.0;               // axes.<axis>.alpha, else the file's alpha for its own axis (0: unknown)
};

// Per axis index (twin/axes.h) with a "cascade" entry; empty when the file has no "cascade" key.
// Strict, one clear line per problem as io::DataError(name, 0, "cascade.x[1]: ..."):
//   "cascade" an object of axis names, each a list of 1..17 sections (at most 16 peaks and one lead);
//   {"kind": "peak", "omega_rad_s" > 0, "rho", "eta" in [0, 1] with eta <= rho (eq. 1),
//    "line_omega_rad_s" > 0 optional}; {"kind": "lead", "w_z_rad_s" > 0, "w_p_rad_s" > 0} (the lead/lag
//   (1 + s/w_z)/(1 + s/w_p), a lag where w_z > w_p); no other key, every number finite;
//   on the file's own axis of a feasible result, the first section is the single-filter keys' peak
//   (omega_rad_s, rho, eta equal to 1e-9 relative);
//   "cascade_design" (optional) an object of axis names with "stages": [{"what", "alpha" >= 0, "sections"}].
std::map<int, FilterFileCascade> read_filter_cascades(const io::FilterResultFile& file, const std::string& name);

}  // namespace scantwin::designer
