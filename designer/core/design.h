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

#include "designer/core/cascade.h"
#include "designer/core/ccp.h"
#include "designer/core/constraints.h"
#include "designer/core/mimo.h"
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
  // CPU time of the thread that designed this axis (CLOCK_THREAD_CPUTIME_ID), without the spectra shared
  // with other axes: what the axis costs on a core of its own (design_axes runs axes in parallel).
  double axis_cpu_s = 0.0;
};

// A between-points value above this factor times the FRF grid's peak, outside the peak's own intervals,
// gets a warning (design_peak_filter): the grid is too coarse for the error spectrum.
inline constexpr double kBetweenPointsFactor = 1.1;

// The coarse scan of the filter plane that seeds a second bisection (optimize_alpha): the CCP is a local
// method, and its path from (rho_ini, eta_ini) can end at a local optimum (strong_cross_coupling: 0.89 of
// the global optimum, the other family of eqs. 19 and 21 binding elsewhere in the plane).
struct SeedScan {
  bool scanned = false;     // the scan ran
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

// What the bisection on alpha (eq. 18) reached, and the alphas it is measured against.
struct AlphaSummary {
  // What the filter supports: eq. 19's closed-form bound min_k |1 + L_k F_k| / |d_k| (>= the
  // bisection's accepted `bisection`; 0 where no filter was found).
  double value = 0.0;
  double bisection = 0.0;  // the alpha the bisection accepted the filter at (0 for the seed point itself)
  double ng = 0.0;         // the bisection's smallest alpha at which its CCP found no filter (0 if none);
                           // not a proof of infeasibility (a CCP step can fail from a distant point)
  double plain = 0.0;      // what the loop without filter supports (closed form, eq. 19 with F = 1)
  double initial = 0.0;    // what the initial filter supports (closed form)
  double lo = 0.0, hi = 0.0;  // the bracket used
};

// The peak frequency: the FRF point of the largest averaged error, or given.
struct PeakSummary {
  double f_hz = 0.0;
  bool given = false;
  std::vector<double> bin_peaks_hz;  // FFT-bin cross-check of the peak, per region (region_bin_peaks_hz)
  BetweenPointsCheck between_points;  // largest averaged |e| between FRF points near the grid's maxima (peak.h)
};

// The initial filter (rho_ini, eta_ini): eqs. 20-22 there and eq. 19 at the bracket's lower end.
struct InitialPoint {
  bool feasible = false;
  std::string report;
};

// Eq. 21's band f_c band[0] <= f < f_c band[1] (absent f_c: not applied).
struct GershgorinBand {
  std::optional<double> f_c_hz;
  double lo_hz = 0.0, hi_hz = 0.0;
};

struct IterationSummary {
  int alpha_steps = 0;      // CCP runs on alpha (lower end, bracket, bisection)
  int socp_total = 0;       // SOCPs solved
  int solver_failures = 0;  // CCP runs that ended with a solver status other than Solved/PrimalInfeasible
  std::vector<AlphaStep> steps;
};

// The constraints at the result: the direct evaluation, the ones that bind, the loop's margins.
struct ConstraintSummary {
  ConstraintCheck check;
  std::vector<ActivePoint> active;
  Margins margins;        // of the loop with the filter
  Margins margins_plain;  // of the loop without filter
};

// The second start of optimize_alpha: the CCP is a local method, so after the bisection from
// (rho_ini, eta_ini) the filter plane is scanned and, where a point supports more, bisected again.
enum class SecondStart {
  NotTried,         // global_seed off, or the loop without filter violates eq. 20 or 21
  NoSeed,           // no scanned point beyond the first result: its verdict stands
  FirstKept,        // the second bisection ended no higher: the first bisection's filter stays
  BisectionUsed,    // the second bisection's filter is the design
  SeedPointUsed,    // the seed point itself, at the alpha it supports (checked directly, not optimized):
                    // the second bisection found no filter or ended lower by more than its resolution
};

struct SecondStartSummary {
  SecondStart outcome = SecondStart::NotTried;
  SeedScan plane;   // scan_filter_plane
  // Where the design found no filter although the loop without filter meets eqs. 20-21 (and no user
  // alpha_min): scan_narrow_filters; the second bisection starts from its best point if that supports
  // more than alpha.plain, else the verdict says no filter does better than none.
  SeedScan narrow;
  double alpha_from_start = 0.0;  // alpha of the bisection from (rho_ini, eta_ini)

  bool ran() const {  // the second bisection ran
    return outcome == SecondStart::FirstKept || outcome == SecondStart::BisectionUsed ||
           outcome == SecondStart::SeedPointUsed;
  }
  bool bisection_used() const { return outcome == SecondStart::BisectionUsed; }
  bool point_used() const { return outcome == SecondStart::SeedPointUsed; }
  bool from_narrow() const { return ran() && narrow.scanned; }  // seeded by the narrow scan
};

// The outcome of design_peak_filter, grouped like a solver summary: the filter, how alpha was
// reached, the constraints that bind, the second start, timings.
struct DesignResult {
  DesignStatus status = DesignStatus::Infeasible;
  bool feasible() const { return status == DesignStatus::Feasible; }
  std::string reason;  // one line when not feasible; empty otherwise
  std::vector<std::string> warnings;
  int axis = 0;
  PeakFilter filter;  // the design (omega the peak frequency; rho, eta the start point where none was found)
  PeakSummary peak;
  AlphaSummary alpha;
  InitialPoint initial_point;
  GershgorinBand gershgorin;
  IterationSummary iterations;
  SecondStartSummary second_start;
  ConstraintSummary constraints;  // at the result
  std::optional<Vec6> rms_without, rms_with;  // eq. 29, per axis (with the whole cascade when there is one)
  // Options::cascade enabled and the single design feasible: the cascade grown from it (cascade.h).
  // Then filter = its first section, alpha.value its alpha, constraints its direct check and margins.
  std::optional<CascadeSummary> cascade;
  Timings timings;

  std::string brief_report() const;
  std::string full_report() const;
};

struct DesignHooks {
  // Called with each SOCP subproblem (step = index into steps being run, iteration 1-based).
  std::function<void(const Subproblem&, int step, int iteration)> on_subproblem;
  bool predict_rms = true;
};

// The single design `result` (feasible, from optimize_alpha on `grid`) grown into the cascade of
// options.cascade (cascade.h): sets result.cascade and the filter, alpha, constraints of the cascade.
void extend_to_cascade(const DesignGrid& grid, const Options& options, DesignResult& result);

// Several axes at once (issue 20): each axis designed as design_peak_filter does (the paper's
// per-axis problem, the other axes' filters 1 in its constraints; its Gershgorin condition covers the
// interaction), then the full MIMO loop with every axis' filters checked (generalized Nyquist, min
// singular value, mimo.h) and eq. 29 predicted with all of them at once (every axis' RMS: the
// paper saw theta_x and theta_y worsen).
struct MultiAxisResult {
  std::vector<DesignResult> axes;   // in the order asked; rms_with of each is with its own filter only
  CascadeSet filters;               // what the MIMO check and the prediction used (feasible axes only)
  MimoCheck mimo;
  std::optional<Vec6> rms_without, rms_with;  // eq. 29 with every feasible axis' filters at once
  double total_s = 0.0;
};
// Throws std::invalid_argument for an empty or repeated axis list and what design_peak_filter throws for.
MultiAxisResult design_axes(const DesignInput& input, const std::vector<int>& axes, const Options& options,
                            const DesignHooks& hooks = {});
// The filters of one result as sections (its cascade, or the single peak filter; empty if infeasible).
Cascade result_sections(const DesignResult& r);

// Throws std::invalid_argument for inconsistent input (grids, axis, options); numerical outcomes are statuses.
DesignResult design_peak_filter(const DesignInput& input, const Options& options, const DesignHooks& hooks = {});

// Called at the end of design_peak_filter: a Feasible result that is not worth applying becomes
// Infeasible with its reason: alpha not above the loop without filter's (alpha.plain) by
// alpha_stop_ratio, or a non-finite filter parameter, alpha or eq. 29 prediction.
void require_worth_applying(const Options& options, DesignResult& result);

// The optimization part only (bisection + CCP) on a prepared grid; used by design_peak_filter and benchmarks.
void optimize_alpha(const DesignGrid& grid, const Options& options, DesignResult& result,
                    const DesignHooks& hooks = {});

}  // namespace scantwin::designer
