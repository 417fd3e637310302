// The full MIMO loop with every axis' filter cascade, checked on the FRF (issue 20; beyond the paper's
// per-axis Gershgorin condition, eq. 21, which is sufficient only):
//
// Generalized Nyquist criterion: the closed loop (I + P C F)^-1 is stable iff det(I + P C F)(s) encircles
// the origin (counter-clockwise) as many times as P C F has open-loop poles in the right half plane.
// The filters' sections add no such poles (a peak's poles have damping eta >= 0, in the left half plane
// for eta > 0; a lead/lag's pole is -w_p < 0), so the count that the controller's and plant's open-loop
// unstable poles ask for is the one of the loop without filters, det(I + P C), whose closed loop is
// the running stage's. Hence: stable with the filters iff the winding number of
//   r(j w) = det(I + P C F) / det(I + P C)
// over the whole imaginary axis is 0. On the FRF grid (w > 0) it is summed as unwrapped phase steps of
// r between neighbouring points; r = 1 at DC (every section has gain 1 there and |P C| -> inf) and
// r -> 1 as P C -> 0 beyond the grid. Below the grid, where |P C| >> 1, r ~ det F = prod_l F_l, whose
// phase from DC is evaluated in closed form (used where r at the first point matches det F within
// 50 %); above it (and else below it) the contour is closed by the straight segment from r to 1 (an assumption about the loop outside the data: that r does not turn around
// the origin there), and the negative half axis is the mirror image (real system): change = 2 x turns.
// `resolved` says the grid resolves it: every phase step below 90 degrees and |r - 1| < 1 where a
// straight closing segment is used (it then keeps a distance from the origin). Near a peak narrower
// than 2 FRF intervals (cascade.h narrow_peak_intervals) r is also evaluated between the FRF points:
// the filters exactly, P C interpolated entrywise in log-magnitude and phase (linear in log f) only
// where det(I + P C) and every diagonal P_ll C_l move by at most 22.5 degrees between the two points;
// steps of r there below 45 degrees; otherwise not resolved. MIMO margin figure: the smallest singular value of I + P C F over the grid (1 / the peak of
// the largest singular value of the sensitivity S = (I + P C F)^-1), beside that of I + P C.
#pragma once

#include <array>
#include <string>

#include "designer/core/filter_section.h"
#include "twin/frequency_response.h"

namespace scantwin::designer {

using CascadeSet = std::array<Cascade, kNumAxes>;  // per axis (empty: F_l = 1)

struct MimoCheck {
  int points = 0;
  double winding_turns = 0.0;   // net turns of r(j w) over w > 0, the contour closed at both ends
  int encirclement_change = 0;  // of det(I + P C F) against det(I + P C), whole contour (2 x turns, rounded)
  double max_phase_step_deg = 0.0;
  double end_deviation = 0.0;   // max(|r(f_first) - 1|, |r(f_last) - 1|)
  bool resolved = false;
  double min_sv = 0.0, min_sv_f_hz = 0.0;              // min_k sigma_min(I + P C F)
  double min_sv_plain = 0.0, min_sv_plain_f_hz = 0.0;  // min_k sigma_min(I + P C)
  bool stable() const { return resolved && encirclement_change == 0; }
  std::string summary() const;  // one line
};

// Throws std::invalid_argument for inconsistent grids or a section with non-finite coefficients.
MimoCheck check_mimo(const PlantFrf& plant, const ControllerFrf& controller, const CascadeSet& filters);

}  // namespace scantwin::designer
