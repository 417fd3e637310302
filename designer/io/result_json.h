// The design result as filter.json (docs/data-formats.md): the filter, alpha, feasibility and the
// eq. 29 prediction, plus iterations, active constraints, margins and timings.
#pragma once

#include <nlohmann/json.hpp>

#include "designer/core/design.h"

namespace scantwin::designer {

nlohmann::json result_to_json(const DesignResult& result);

}  // namespace scantwin::designer
