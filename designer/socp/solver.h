// Primal-dual interior-point SOCP solver: homogeneous self-dual embedding, Nesterov-Todd scaling,
// Mehrotra predictor-corrector, normal equations on CHOLMOD with iterative refinement.
// Solves the problem type of designer/socp/problem.h.
#pragma once

#include "designer/socp/problem.h"
#include "designer/socp/result.h"
#include "designer/socp/settings.h"

namespace scantwin::socp {

// Throws std::invalid_argument for an inconsistent problem or settings; every numerical outcome
// (infeasible, unbounded, iteration limit, trouble) is a Result::status.
Result solve(const Problem& problem, const Settings& settings = {});

}  // namespace scantwin::socp
