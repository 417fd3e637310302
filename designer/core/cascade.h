// A cascade of peak filters with tuned frequencies and an optional lead/lag compensator on one axis,
// designed jointly on the paper's constraints (eqs. 19-22) evaluated on the whole cascade (issue 20;
// the paper's section 4.5 names it as the next step: "additional peak filters with phase compensators
// and total optimization").
//
// F_l(s) = prod_k F_lk(s), each section N_k / D_k with N_k, D_k affine in its coefficients
// (filter_section.h). With the other sections fixed inside L_o = L0 prod_{i != k} F_i, the constraints
// multiplied by |D_k| (as eqs. 23-25) read, per FRF point,
//   eq. 19  alpha |d| |D_k(x)|            <= |L_o N_k(x) + D_k(x)|
//   eq. 20  r_m |D_k(x)|                  <= |L_o N_k(x) + sigma D_k(x)|
//   eq. 21  lambda |L_o| |N_k(x)|         <= |L_o N_k(x) + D_k(x)|        (r_g = lambda |L|, eq. 17)
// both sides convex in x: a difference of convex functions, and the CCP's linearization of the right
// side at the previous iterate (eqs. 26-28) gives one 3-dim second-order cone per point: an inner
// approximation, so every subproblem solution meets eqs. 19-21 at that alpha.
// Eq. 22 in the (a, b, c) form: 0 <= beta c <= b (linear) and rho <= 1 <=> b <= 2 sqrt(a), i.e.
// ||(b, a - 1)|| <= a + 1 (one more cone, exact); a = omega^2 in [(1 - band)^2, (1 + band)^2] line^2.
//
// Method: block-coordinate CCP with alpha ascent (no bisection), plus joint steps (below). In each subproblem alpha is the
// cascade's current closed-form bound alpha_i (eq. 19, min_k |1 + L_k| / |d_k|); a scalar g is
// maximized with eq. 19's cones tightened by g alpha_i |d| |D_k(x_prev)| (i.e. the linearized
// room for a larger alpha). x_prev (g = 0) is feasible, so the optimum has g >= 0, and every point
// on the segment from x_prev to the solution meets eqs. 19-21 at alpha_i (convex set, inner
// approximation): a line search on that segment takes the point with the largest true alpha. Every
// accepted iterate is verified directly (check_cascade) and raises alpha: the design never ends
// below its start, the paper's single filter.
//
// Growth: the single design (with its plane-scan second start) is the start; a new peak section is
// placed on the largest local maximum of the predicted error spectrum |d| / |1 + L| (the point where
// eq. 19 binds first) outside the other sections' bands, starting from the identity rho = eta = 0
// (F = 1, feasible) or from the best point of a direct scan of its (omega, rho, rho / eta) space
// with the other sections fixed (the plane scan's second start, generalized); the compensator starts
// from the identity (w_z = w_p) or from the best point of a direct scan of (w_z, w_p / w_z).
// After each new section, sweeps over all sections (block steps, then joint steps: the loop linearized
// in every section's coefficients at once, eqs. 19-20 as rows and eq. 21 as cones, in a trust region,
// taken only where the true cascade improves; a sweep's joint steps end where one raises alpha by less
// than cascade.joint_min_gain, as a section's block steps do at 1e-4) until alpha rises by less than the
// bisection's resolution (alpha_stop_ratio) per sweep.
//
// Beyond eqs. 19-22 (they hold on the FRF points only): every accepted iterate keeps the axis' own
// Nyquist count (winding of (1 + L) / (1 + L0), closed below the grid by the filters' closed form);
// where a peak is narrower than 2 FRF intervals, the count and eqs. 20-21 are also evaluated between
// the FRF points within 30 widths of it (the sections' own response exactly, L0 interpolated in
// log-magnitude and phase only where neighbouring points show it smooth; refused where they do not),
// and a new peak must be resolved by the data (eta >= half an FRF interval at its omega, so that its
// half-power band holds an FRF point where eq. 19 sees it). Where the paper's
// filter itself cannot be shown on the grid, the growth starts from the best resolvable filter on its
// line and the paper's filter stays unless the cascade supports a larger alpha.
#pragma once

#include <string>
#include <vector>

#include "designer/core/constraints.h"
#include "designer/core/filter_section.h"
#include "designer/core/options.h"

namespace scantwin::designer {

// Where a peak is narrower than the FRF points resolve (eta < kNarrowPeakSpacings FRF intervals at its
// omega), the cascade is evaluated between the points too: the intervals [k, k + 1] within
// kNarrowPeakSpan widths (eta omega) of it, each split into m sub-intervals, kNarrowPeakSubSteps per
// width (relative spacing <= eta / 4). The sections' response is exact there; the loop without filter
// is interpolated, and only where the caller finds it smooth (cascade.cpp, mimo.cpp).
inline constexpr double kNarrowPeakSpacings = 2.0, kNarrowPeakSpan = 30.0, kNarrowPeakSubSteps = 4.0;
inline constexpr int kNarrowPeakMaxSub = 4096;
struct RefinedInterval {
  std::size_t k;  // between freq_hz[k] and freq_hz[k + 1]
  int m;          // sub-intervals
};
// Sorted by k, one entry per interval (the largest m). False for a peak that cannot be evaluated so: rho > 0
// with eta = 0 (undamped poles) or more than kNarrowPeakMaxSub sub-intervals.
bool narrow_peak_intervals(const std::vector<double>& freq_hz, const Cascade& c, std::vector<RefinedInterval>& out);

// L_k = L0_k F(j w_k) of the cascade at every FRF point.
std::vector<cdouble> cascade_loop(const DesignGrid& g, const Cascade& c);

// Eq. 22 over the peak sections (max of beta eta - rho, -eta, rho - 1) and, for a lead/lag, -min(w_z, w_p)
// (> 0 violates); -1 for a cascade without sections.
double cascade_params_22(const Cascade& c, double beta);

// The direct check of eqs. 19-22 of the whole cascade (no linearization, no solver).
ConstraintCheck check_cascade(const DesignGrid& g, const Cascade& c, double alpha, double tol = 1e-9,
                              double active_tol = 1e-3);

struct CascadeStage {
  std::string what;     // e.g. "single filter (paper)", "omega tuned", "peak 2 at 7.51 Hz", "compensator"
  double alpha = 0.0;   // the cascade's alpha after the stage (eq. 19's closed-form bound)
  int sections = 0;     // sections after the stage
};

struct CascadeSummary {
  Cascade sections;           // the design; sections[0] is the paper's filter (its line, maybe tuned)
  double alpha = 0.0;         // eq. 19's closed-form bound of the cascade (less 1e-12 relative)
  double alpha_single = 0.0;  // the start: the paper's single filter
  std::vector<CascadeStage> stages;
  int sweeps = 0, socps = 0, accepted = 0, solver_failures = 0;
  int joint_steps = 0, joint_taken = 0, joint_stationary = 0;  // joint steps tried, taken, ending a sweep's (no ascent)
  int joint_small = 0;        // joint steps ending a sweep's by a gain below cascade.joint_min_gain
  int seed_points = 0;        // points of the direct scans for new sections' starts
  int seeds_used = 0;         // new sections started from a scan point instead of the identity
  std::vector<std::string> notes;
  double time_s = 0.0;
};

// Extends the verified single filter `single` (at omega = g.omega_rad_s, supporting single_alpha) to
// the cascade of options.cascade. Throws std::invalid_argument if options.cascade is not enabled;
// throws std::logic_error if an accepted iterate fails the direct check (internal invariant).
CascadeSummary design_cascade(const DesignGrid& g, const PeakFilter& single, double single_alpha,
                              const Options& options);

// The running designer's growth (designer/node): the running cascade `running` plus one peak on the
// line line_hz (0: the largest line outside its sections' bands, |d| / |1 + L| of the running loop),
// designed by block CCP steps on its own coefficients with the running sections fixed in the loop
// (they stay as they run: no swap; their lines, suppressed in the errors, would be undervalued). The result
// is never below the running cascade's alpha (it stays where nothing raises alpha, with a note); a
// running cascade that fails the direct check on this grid is returned unchanged with a note.
CascadeSummary grow_cascade(const DesignGrid& g, const Cascade& running, const Options& options,
                            double line_hz = 0.0);

}  // namespace scantwin::designer
