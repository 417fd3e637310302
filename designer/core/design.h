// The data-based peak-filter design (paper section 3, flowchart Fig. 7): disturbance estimate (eq. 10),
// peak frequency, bisection on alpha (eq. 18) with a CCP (eqs. 23-28) at each alpha, eq. 29 prediction.
//
// Bisection: arithmetic midpoint of [alpha_ok, alpha_ng] until alpha_ng / alpha_ok <= alpha_stop_ratio.
// Each CCP starts from the last accepted (rho, eta) (warm start; a cold restart at every alpha gets
// stuck far below the optimum). Bracket: alpha_min/alpha_max from Options, else
//   lower end: the closed-form alpha the initial filter supports, min_k |1 + L_ini,k| / |d_k| (eq. 19
//              with F fixed), slightly reduced for the constraint margin;
//   upper end: doubling from the lower end (each step a warm-started CCP) until an alpha is infeasible.
// A numerical outcome (infeasible, solver trouble) is a status, never an exception.
#pragma once

#include <functional>
#include <optional>

#include <string>
#include <vector>

#include "designer/core/ccp.h"
#include "designer/core/constraints.h"
#include "designer/core/options.h"
#include "designer/core/peak.h"
#include "twin/frequency_response.h"
#include "twin/peak_filter.h"
#include "twin/scan_record.h"

namespace scantwin::designer {

struct DesignInput {
  PlantFrf plant;
  ControllerFrf controller;
  ScanRecord errors;
  std::optional<DisturbanceSpectrum> disturbance;  // absent: estimated from errors (eq. 10)
  int axis = 0;
  std::optional<double> omega_rad_s;                // absent: peak of the averaged error spectrum
};

enum class DesignStatus {
  Feasible,      // a filter satisfying eqs. 19-22 (checked directly) at alpha
  Infeasible,    // no filter found even at the lower end of the bracket (see reason)
  SolverFailure  // the SOCP solver failed at the lower end (see reason); nothing verified
};
const char* to_string(DesignStatus status);

struct AlphaStep {
  std::string phase;  // "lower", "upper", "bisection", "alpha_max"
  double alpha = 0.0;
  CcpOutcome outcome = CcpOutcome::SolverFailure;
  double rho = 0.0, eta = 0.0;  // the CCP's result (Feasible) or the start point
  int ccp_iterations = 0;
  bool ccp_converged = false;
  std::string note;
};

struct ActivePoint {
  std::string family;  // ws_19, circle_20, gershgorin_21, params_22
  double f_hz = 0.0;   // 0 for params_22
  double value = 0.0;  // normalized g (0 = exactly active)
};

struct Timings {
  double spectra_s = 0.0, grid_s = 0.0, optimization_s = 0.0, solver_s = 0.0, prediction_s = 0.0, total_s = 0.0;
};

// A between-points value above this factor times the FRF grid's peak, outside the peak's own intervals,
// gets a warning (design_peak_filter): the grid is too coarse for the error spectrum.
inline constexpr double kBetweenPointsFactor = 1.1;

// The coarse scan of the filter plane that seeds a second bisection (optimize_alpha): the CCP is a local
// method, and its path from (rho_ini, eta_ini) can end at a local optimum (strong_cross_coupling: 0.89 of
// the global optimum, the other family of eqs. 19 and 21 binding elsewhere in the plane).
struct SeedScan {
  int points = 0;           // (rho, eta) pairs evaluated
  int feasible_points = 0;  // of them, strictly satisfying eqs. 20-22 (margin kSeedMargin)
  bool found = false;       // a feasible point supports a larger alpha than alpha_floor
  double rho = 0.0, eta = 0.0;
  double alpha_limit = 0.0;  // the best point's alpha bound of eq. 19 (closed form, alpha_limit())
  double time_s = 0.0;       // wall time of the scan
};
// Relative margin by which a scanned point must satisfy eqs. 20-21 (and eq. 22's beta) to be a seed: a
// seed must be strictly feasible for its own linearization, which tightens by Options::constraint_margin.
inline constexpr double kSeedMargin = 1e-6;
// Evaluates eqs. 20-22 directly at rho = i / R (i = 1..R), rho / eta = beta (1e4)^(j / (E - 1)) (j =
// 0..E-1) (R = E = 20) and returns the feasible point with the largest alpha bound of eq. 19, if that
// bound exceeds alpha_floor. Points whose bound cannot exceed it are abandoned early.
SeedScan scan_filter_plane(const DesignGrid& grid, const Options& options, double alpha_floor);
// Narrow filters below the plane's rho range, for a design that found no filter although the loop
// without filter meets eqs. 20-21: rho = 1e-2 x 10^(-i/2) (i = 0..12, down to 1e-8), rho / eta = beta
// (1 + kSeedMargin) x {1, 10, 100}; the feasible point (eqs. 20-22, margin kSeedMargin) with the largest
// alpha bound of eq. 19, whatever its alpha (alpha_floor 0: found = some point is feasible).
SeedScan scan_narrow_filters(const DesignGrid& grid, const Options& options);

struct DesignResult {
  DesignStatus status = DesignStatus::Infeasible;
  bool feasible = false;
  std::string reason;  // one line when not feasible; empty otherwise
  std::vector<std::string> warnings;
  int axis = 0;
  PeakFilter filter;  // the design (omega the peak frequency; rho, eta the start point where none was found)
  double f_peak_hz = 0.0;
  bool omega_given = false;
  std::vector<double> bin_peaks_hz;  // FFT-bin cross-check of the peak, per region (region_bin_peaks_hz)
  BetweenPointsCheck between_points;  // largest averaged |e| between FRF points near the grid's maxima (peak.h)
  // alpha: what the filter supports, eq. 19's closed-form bound min_k |1 + L_k F_k| / |d_k| (>= the
  // bisection's accepted alpha_bisection; 0 for the seed point itself, design.cpp).
  double alpha = 0.0, alpha_bisection = 0.0;
  double alpha_ng = 0.0;        // the bisection's smallest alpha at which its CCP found no filter (0 if none);
                                // not a proof of infeasibility (a CCP step can fail from a distant point)
  double alpha_plain = 0.0;     // alpha the loop without filter supports (closed form, eq. 19 with F = 1)
  double alpha_initial = 0.0;   // alpha the initial filter supports (closed form)
  double alpha_lo = 0.0, alpha_hi = 0.0;  // bracket used
  bool initial_point_feasible = false;    // eqs. 20-22 at (rho_ini, eta_ini) and eq. 19 at alpha_lo
  std::string initial_point_report;
  std::optional<double> f_c_hz;
  double gershgorin_lo_hz = 0.0, gershgorin_hi_hz = 0.0;
  int bisection_steps = 0;       // CCP runs on alpha (lower end, bracket, bisection)
  int ccp_iterations_total = 0;  // SOCPs solved
  int solver_failures = 0;       // CCP runs that ended with a solver status other than Solved/PrimalInfeasible
  std::vector<AlphaStep> steps;
  // The second bisection from the plane scan's best point (optimize_alpha): run only when the scan
  // found a point beyond the first bisection's alpha (x alpha_stop_ratio); used when it ends higher.
  SeedScan seed_scan;
  bool seed_scanned = false, seed_run = false, seed_used = false;
  // The second bisection found no filter (its SOCPs failed): the result is the seed point itself, at the
  // alpha it supports (checked directly; not optimized by the CCP).
  bool seed_point_used = false;
  // Where the design found no filter although the loop without filter meets eqs. 20-21 (and no user
  // alpha_min): the narrow filters' scan (scan_narrow_filters); the second bisection starts from its best
  // point if that supports more than alpha_plain, else the verdict says no filter does better than none.
  SeedScan narrow_scan;
  bool narrow_scanned = false, narrow_seed = false;
  double alpha_from_start = 0.0;  // alpha of the bisection from (rho_ini, eta_ini)
  ConstraintCheck check;         // direct evaluation at the result
  std::vector<ActivePoint> active;
  Margins margins;               // of the loop with the filter
  Margins margins_plain;         // of the loop without filter
  std::optional<Vec6> rms_without, rms_with;  // eq. 29, per axis
  Timings timings;

  std::string brief_report() const;
  std::string full_report() const;
};

struct DesignHooks {
  // Called with each SOCP subproblem (step = index into steps being run, iteration 1-based).
  std::function<void(const Subproblem&, int step, int iteration)> on_subproblem;
  bool predict_rms = true;
};

// Throws std::invalid_argument for inconsistent input (grids, axis, options); numerical outcomes are statuses.
DesignResult design_peak_filter(const DesignInput& input, const Options& options, const DesignHooks& hooks = {});

// The optimization part only (bisection + CCP) on a prepared grid; used by design_peak_filter and benchmarks.
void optimize_alpha(const DesignGrid& grid, const Options& options, DesignResult& result,
                    const DesignHooks& hooks = {});

}  // namespace scantwin::designer
