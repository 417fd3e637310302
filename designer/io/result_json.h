// The design result as filter.json (docs/data-formats.md): the filter, alpha, feasibility and the
// eq. 29 prediction, plus iterations, active constraints, margins and timings.
#pragma once

#include <nlohmann/json.hpp>

#include "designer/core/design.h"

namespace scantwin::designer {

nlohmann::json result_to_json(const DesignResult& result);

// filter.json's "cascade" entry of one axis: [{"kind": "peak", "omega_rad_s", "rho", "eta",
// "line_omega_rad_s"}, {"kind": "lead", "w_z_rad_s", "w_p_rad_s"}, ...] (docs/data-formats.md).
nlohmann::json cascade_sections_json(const Cascade& c);
// How the cascade was reached ("cascade_design" of one axis): stages with alpha, iterations, notes.
nlohmann::json cascade_design_json(const CascadeSummary& c);

}  // namespace scantwin::designer
