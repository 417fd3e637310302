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

// Several axes (or a cascade, with its MIMO check): filter.json of the first axis' result with
// "cascade" (and "cascade_design") of every feasible axis, "axes" (per axis: feasible, alpha, reason),
// "mimo" (mimo.h) and "predicted_rms" with every axis' filters at once; "feasible" / "reason" as given
// (false where an axis found no filter or the MIMO loop is not shown stable).
nlohmann::json multi_result_to_json(const MultiAxisResult& m, bool feasible, const std::string& reason);

}  // namespace scantwin::designer
