// The twin's model-based stability verdict for a filter set (the twin is a twin: it knows its
// physics). The discrete closed loop of the plant (twin/plant.h: rigid body, flexible modes,
// coupling, the exact ZOH with the input delay as buffer states), the fixed controller
// (twin/controller.h, its realized SOS cascade) and each axis' filter chain as realized
// (twin/filter_chain.h) is one state matrix A (twin/closed_loop.h dense_closed_loop); the loop is
// asymptotically stable iff the spectral radius of A is < 1.
//
// The eigenvalues are computed after a diagonal balancing of A (twin/lti.h eigenvalues_balanced:
// powers of 2, exact; the plant's states in m and rad meet outputs in count, so rows and columns
// differ by 1e9 and more).
#pragma once

#include <array>

#include "twin/filter_chain.h"

namespace scantwin::twin {

struct Scenario;

struct ModelStability {
  int states = 0;                 // of the closed loop
  double spectral_radius = 0.0;   // max |eig A|
  double slowest_f_hz = 0.0;      // angle of that eigenvalue, as a frequency (Hz)
  // Its decay rate -ln(radius) / Ts (1/s); < 0: grows.
  double slowest_decay_per_s = 0.0;
};

// Throws std::invalid_argument for an invalid scenario or filter section.
ModelStability closed_loop_stability(const Scenario& model, const std::array<FilterChain, kNumAxes>& filters);

}  // namespace scantwin::twin
