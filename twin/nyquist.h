// The twin's own stability verdict for a filter set, from FRF data (what transfers to a real machine
// with an FRF analyser): a generalized Nyquist count, written independently of the designer's
// (designer/core/mimo.*), on the twin's identified FRF and the filters as the twin realizes them
// (twin/filter_chain.h, discrete: the contour is the unit circle z = e^{j w Ts}, 0 <= w <= pi / Ts).
//
// Why the count, not the margins: eq. 20 (circle) and eq. 21 (Gershgorin) are tested at grid points
// only; a peak that lifts |L| far above 1 where the loop's phase is wrong can trace a large circle
// around -1 that never comes near the margin circle: the loop gains two crossovers and two unstable
// closed-loop poles while every point passes. The count sees that.
//
// The ratio. L0 = P C (the loop without filters: the stage's running loop, stable), L = P C F with
// F = diag(F_l) stable (every section's poles inside the unit circle; stage_sim checks that first).
// det(I + L) = char_cl(L) / char_ol(L) (P strictly proper), and char_ol(L) = char_ol(L0) den_F, so
//   R(z) = det(I + L) / det(I + L0) = char_cl(L) / (char_cl(L0) den_F),
// degrees n0 + nf over n0 + nf. Around the unit circle (counter-clockwise) R winds
// (zeros inside) - (poles inside) = (n0 + nf - U) - n0 - nf = -U times, U = closed-loop poles of the
// filtered loop on or outside the unit circle. So: stable iff the winding change of R is 0, and
// U = -change. The lower half of the circle mirrors the upper (real system): change = 2 x turns of R
// over 0 <= w <= pi / Ts. The same for one axis alone: R_l = (1 + P_ll C_l F_l) / (1 + P_ll C_l).
//
// Closing the contour beyond the FRF grid [w_0, w_K] (no data there; the assumption is written out,
// and where it cannot be made the count is refused, "unresolved"):
//  * Below w_0 the loop gain is large. With S0 = (I + L0)^-1 and diagonal F,
//      R = det F det(I - S0 (I - F^-1)),
//    det F is exact (the filters are known analytically) and its phase is unwrapped densely from DC
//    (where F = 1); the second factor Q stays within |Q - 1| <= b_lo = (1 + s q)^nf - 1 (nf filtered
//    axes: I - F^-1 has rank nf; |det(I + E) - 1| <= prod(1 + sigma_i(E)) - 1), q = sup |1 - 1/F_l|
//    below w_0 (sampled), s = mu / (1 - mu) >= ||S0||, mu = out_of_band_factor x sigma_max(L0^-1)(w_0):
//    ASSUMED: below the grid the loop's inverse is nowhere more than out_of_band_factor times larger
//    than at its first point (the loop gain grows towards DC: integrators, rigid body). b_lo < 1
//    keeps Q in the right half plane, so Q adds arg Q(w_0) and no turn.
//  * Above w_K the loop gain is small: R = det(I + T0 (F - I)), T0 = (I + L0)^-1 L0, ||T0|| <= l / (1 - l),
//    l = out_of_band_factor x sigma_max(L0)(w_K) (ASSUMED likewise: the loop gain beyond the grid stays
//    below that), |R - 1| <= b_hi = (1 + ||T0|| p)^nf - 1, p = sup |F_l - 1| above w_K (sampled up to
//    Nyquist). b_hi < 1: R closes to R(-1) > 0 without a turn.
//  b_lo, b_hi >= max_closure_bound: the grid does not reach far enough from the filters (or the loop
//  is not high/low enough at its ends); refused.
//
// Resolution. The grid resolves the FRF, not necessarily a sharp filter: a peak of width eta omega
// below the grid spacing can turn R around between two points. Rather than reject every narrow
// filter, the twin refines where the filter asks for it: between grid points L0 is interpolated
// entrywise in log-magnitude and phase, linearly in log f (the identification's own interpolation
// onto the grid, exact for power laws), while F is evaluated exactly at each refined point. A segment
// is split (at its geometric mean) until (a) R steps by at most max_phase_step_rad, (b) every F_l
// changes by at most max_filter_change relative, and (c) it is no wider than half the width of any
// filter pole it lies within feature_span widths of (a narrow peak whose tails are flat at both
// ends is still seen). The refined count is trustworthy only where L0 itself is resolved: the phase
// of det(I + L0) and of every diagonal L0_ll may step by at most max_loop_step_rad between grid
// points, else the FRF is too coarse and the count is refused. A segment still failing (a)-(c) after
// max_bisections halvings, or more than max_evaluations evaluations in all: refused, naming where.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "twin/filter_chain.h"
#include "twin/frequency_response.h"

namespace scantwin::twin {

struct NyquistOptions {
  double max_phase_step_rad = 0.3927;    // pi / 8: step of arg R between evaluated points
  double max_filter_change = 0.05;       // |F_l(b) / F_l(a) - 1| between evaluated points
  double max_loop_step_rad = 0.7854;     // pi / 4: step of arg det(I + L0), arg L0_ll between grid points
  double feature_span = 30.0;            // widths around a filter pole resolved to half a width
  int max_bisections = 24;               // per segment
  long max_evaluations = 400000;         // in all
  double out_of_band_factor = 2.0;       // the assumption beyond the grid (see above)
  double max_closure_bound = 0.5;        // b_lo, b_hi must stay below (< 1 is the proof's limit)
  void validate() const;                 // throws std::invalid_argument
};

struct WindingCount {
  bool resolved = false;
  std::string problem;        // why not resolved (one line), empty if resolved
  double problem_f_hz = 0.0;
  double turns = 0.0;              // net turns of R over 0 <= w <= pi / Ts (contour closed at both ends)
  int encirclement_change = 0;     // of det(I + P C F) against det(I + P C), whole circle (= 2 turns)
  int unstable_poles_added() const { return -encirclement_change; }
  double max_phase_step_rad = 0.0; // largest step of arg R between evaluated points (after refinement)
  double closure_low = 0.0, closure_high = 0.0;  // b_lo, b_hi
  long evaluations = 0;            // points where R (or F alone) was evaluated
  bool stable() const { return resolved && encirclement_change == 0; }
  std::string summary() const;     // one line
};

// MIMO: L0[k] = P(w_k) diag C(w_k) (count/count) on the strictly increasing grid f_hz (> 0, below the
// Nyquist frequency 1 / (2 Ts)); filters[l]: axis l's chain (empty: F_l = 1). Throws
// std::invalid_argument for inconsistent data (sizes, grid, non-finite); a count that cannot be
// trusted is resolved = false with the reason.
WindingCount mimo_winding_change(const std::vector<double>& f_hz, const std::vector<Mat6c>& L0,
                                 const std::array<FilterChain, kNumAxes>& filters, double Ts_s,
                                 const NyquistOptions& options = {});
// SISO: one axis' loop L0[k] = P_ll C_l with its chain.
WindingCount siso_winding_change(const std::vector<double>& f_hz, const std::vector<cdouble>& L0,
                                 const FilterChain& filter, double Ts_s, const NyquistOptions& options = {});

}  // namespace scantwin::twin
