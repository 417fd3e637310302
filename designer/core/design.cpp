#include "designer/core/design.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "designer/core/disturbance.h"
#include "designer/core/prediction.h"
#include "designer/core/spectra.h"
#include "designer/core/version.h"
#include "twin/format.h"

namespace scantwin::designer {



const char* to_string(DesignStatus status) {
  switch (status) {
    case DesignStatus::Feasible: return "feasible";
    case DesignStatus::Infeasible: return "infeasible";
    case DesignStatus::SolverFailure: return "solver_failure";
  }
  return "?";
}

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

std::string g6(double v) { return format_g(v, 6); }
std::string g12(double v) { return format_g(v, 12); }

// Runs one CCP, records the step, returns it.
const CcpResult& run_step(const DesignGrid& grid, const Options& options, DesignResult& result, const DesignHooks& hooks,
                          const std::string& phase, double alpha, double rho0, double eta0, CcpResult& storage) {
  const int step_index = static_cast<int>(result.steps.size());
  SubproblemHook hook;
  if (hooks.on_subproblem)
    hook = [&](const Subproblem& sp, int it) { hooks.on_subproblem(sp, step_index, it); };
  storage = run_ccp(grid, alpha, rho0, eta0, options, hook);
  AlphaStep s;
  s.phase = phase;
  s.alpha = alpha;
  s.outcome = storage.outcome;
  s.rho = storage.outcome == CcpOutcome::Feasible ? storage.rho : rho0;
  s.eta = storage.outcome == CcpOutcome::Feasible ? storage.eta : eta0;
  s.ccp_iterations = static_cast<int>(storage.iterates.size());
  s.ccp_converged = storage.converged;
  s.note = storage.note;
  result.steps.push_back(s);
  ++result.bisection_steps;
  result.ccp_iterations_total += s.ccp_iterations;
  result.timings.solver_s += storage.solve_time_s;
  if (storage.solver_trouble) {
    ++result.solver_failures;
    result.warnings.push_back("alpha = " + g6(alpha) + ": " + storage.note);
  }
  return storage;
}

}  // namespace

namespace {
// The result's filter: (rho, eta), feasible at alpha, reported at the alpha it supports (eq. 19's bound,
// >= alpha); its direct check of eqs. 19-22 there, active constraints and margins. Every filter put here
// was verified already (an accepted CCP point, or a scan point that meets eqs. 20-21 with margin and
// eq. 19 at its closed-form alpha bound): a failed check is an internal invariant.
void set_verified_filter(const DesignGrid& grid, const Options& options, double rho, double eta, double alpha,
                         DesignResult& result) {
  result.status = DesignStatus::Feasible;
  result.feasible = true;
  result.reason.clear();
  // alpha: what the filter supports (eq. 19's closed-form bound less a relative 1e-12, so that eq. 19
  // holds strictly despite rounding in any re-evaluation; at least the accepted alpha).
  result.alpha_bisection = alpha;
  const double own = alpha_limit(grid, rho, eta) * (1.0 - 1e-12);
  result.alpha = std::isfinite(own) && own > alpha ? own : alpha;
  result.filter.rho = rho;
  result.filter.eta = eta;
  result.check = check_constraints(grid, rho, eta, result.alpha, 1e-9, options.active_tol);
  if (!result.check.holds())
    throw std::logic_error("design: accepted filter fails the direct constraint check: " +
                           result.check.violation_summary());
  result.active.clear();
  for (const FamilyCheck* f : {&result.check.ws_19, &result.check.circle_20, &result.check.gershgorin_21})
    for (const auto& [f_hz, v] : f->active) result.active.push_back({f->name, f_hz, v});
  if (std::abs(grid.beta * eta - rho) <= options.active_tol * rho)
    result.active.push_back({"params_22_rho_eq_beta_eta", 0.0, grid.beta * eta - rho});
  if (rho >= 1.0 - options.active_tol) result.active.push_back({"params_22_rho_eq_1", 0.0, rho - 1.0});
  result.margins = loop_margins(grid, rho, eta);
}

// The paper's procedure: bisection on alpha from (options.rho_ini, options.eta_ini), each CCP started from
// the last accepted (rho, eta) (optimize_alpha adds the plane scan's second start).
void bisect_alpha(const DesignGrid& grid, const Options& options, DesignResult& result, const DesignHooks& hooks) {
  const auto t0 = Clock::now();
  const double rho0 = options.rho_ini, eta0 = options.eta_ini;
  result.axis = grid.axis;
  result.filter.omega_rad_s = grid.omega_rad_s;
  if (result.f_peak_hz == 0.0) result.f_peak_hz = grid.omega_rad_s / (2.0 * M_PI);
  result.f_c_hz = grid.f_c_hz;
  result.gershgorin_lo_hz = grid.band_lo_hz;
  result.gershgorin_hi_hz = grid.band_hi_hz;
  if (!grid.f_c_hz)
    result.warnings.push_back("|P_ll C_l| has no gain crossover on the FRF grid: the Gershgorin condition (eq. 21) is not applied");

  result.alpha_plain = alpha_limit(grid, 1.0, 1.0);  // F = 1 when rho = eta
  result.alpha_initial = alpha_limit(grid, rho0, eta0);
  if (!std::isfinite(result.alpha_initial))
    throw std::invalid_argument("the disturbance spectrum of the designed axis is zero at every FRF point");

  // Lower end of the bracket and the initial point's feasibility (eqs. 20-22; eq. 19 at alpha_lo).
  const double m = options.constraint_margin;
  double alpha_lo = options.alpha_min ? *options.alpha_min : result.alpha_initial / (1.0 + 2.0 * m + 1e-9);
  if (!options.alpha_min && options.alpha_max && alpha_lo >= *options.alpha_max) alpha_lo = *options.alpha_max / 2.0;
  const ConstraintCheck init = check_constraints(grid, rho0, eta0, alpha_lo, 1e-9, options.active_tol);
  result.initial_point_feasible = init.holds();
  result.initial_point_report = "initial filter (rho_ini, eta_ini) = (" + g6(rho0) + ", " + g6(eta0) + ") at alpha = " +
                                g6(alpha_lo) + ": " + init.violation_summary() + "; it supports alpha <= " +
                                g6(result.alpha_initial) + " (eq. 19)";
  if (!result.initial_point_feasible)
    result.warnings.push_back("the initial point is NOT feasible: " + result.initial_point_report +
                              "; the CCP is tried from it anyway (its solutions satisfy eqs. 19-22 by construction)");

  CcpResult ccp;
  result.alpha_lo = alpha_lo;
  run_step(grid, options, result, hooks, "lower", alpha_lo, rho0, eta0, ccp);
  if (ccp.outcome != CcpOutcome::Feasible) {
    result.feasible = false;
    result.status = ccp.outcome == CcpOutcome::Infeasible ? DesignStatus::Infeasible : DesignStatus::SolverFailure;
    const ConstraintCheck plain = check_constraints(grid, 1.0, 1.0, alpha_lo, 1e-9, options.active_tol);
    std::string why;
    if (plain.circle_20.violations > 0 || plain.gershgorin_21.violations > 0) {
      ConstraintCheck p2 = plain;
      p2.ws_19.violations = 0;  // report the stability families of the plain loop (F = 1: eq. 22 does not apply)
      p2.params_22 = -1.0;
      why = "the loop without filter already violates: " + p2.violation_summary();
    } else if (!init.holds()) {
      why = "at the initial filter: " + init.violation_summary();
    } else {
      why = "eq. 19 cannot be met (the initial filter supports alpha <= " + g6(result.alpha_initial) + ")";
    }
    if (result.status == DesignStatus::Infeasible)
      result.reason = "no peak filter satisfies the constraints at alpha = " + g6(alpha_lo) + " (lower end): " + why;
    else
      result.reason = "SOCP solver failed at the lower end alpha = " + g6(alpha_lo) + ": " + ccp.note + " (" + why + ")";
    result.alpha = 0.0;
    result.filter.rho = rho0;
    result.filter.eta = eta0;
    result.check = check_constraints(grid, rho0, eta0, alpha_lo, 1e-9, options.active_tol);
    result.margins = loop_margins(grid, rho0, eta0);
    result.timings.optimization_s = seconds_since(t0);
    return;
  }
  double ok = alpha_lo, rho = ccp.rho, eta = ccp.eta;
  double ng = 0.0;
  bool ng_tested = false;

  auto accept = [&](const CcpResult& c, double alpha) {
    ok = alpha;
    rho = c.rho;
    eta = c.eta;
  };

  if (options.alpha_max) {
    ng = *options.alpha_max;
  } else {
    double a = ok;
    for (int i = 0; i < options.max_bracket_doublings; ++i) {
      a *= 2.0;
      run_step(grid, options, result, hooks, "upper", a, rho, eta, ccp);
      if (ccp.outcome == CcpOutcome::Feasible) {
        accept(ccp, a);
      } else {
        ng = a;
        ng_tested = true;
        break;
      }
    }
    if (!ng_tested) {
      ng = a;
      result.warnings.push_back("no infeasible alpha found after " + std::to_string(options.max_bracket_doublings) +
                                " doublings; alpha is limited by the search");
    }
  }
  result.alpha_hi = ng;

  int steps = 0;
  while (ng > ok && ng / ok > options.alpha_stop_ratio && steps < options.max_bisection_steps) {
    ++steps;
    const double mid = 0.5 * (ok + ng);  // arithmetic midpoint
    run_step(grid, options, result, hooks, "bisection", mid, rho, eta, ccp);
    if (ccp.outcome == CcpOutcome::Feasible) {
      accept(ccp, mid);
    } else {
      ng = mid;
      ng_tested = true;
    }
  }
  if (options.alpha_max && !ng_tested) {
    run_step(grid, options, result, hooks, "alpha_max", *options.alpha_max, rho, eta, ccp);
    if (ccp.outcome == CcpOutcome::Feasible) {
      accept(ccp, *options.alpha_max);
      result.warnings.push_back("alpha_max = " + g6(*options.alpha_max) +
                                " is feasible: the bracket limits alpha (raise alpha_max)");
      ng = 0.0;
    } else {
      ng_tested = true;
    }
  }

  result.alpha_ng = ng_tested ? ng : 0.0;
  set_verified_filter(grid, options, rho, eta, ok, result);
  result.timings.optimization_s = seconds_since(t0);
}
}  // namespace

namespace {
// The scans' grids: the plane's rho = i / kPlaneRho (i = 1..kPlaneRho), kPlaneGain peak gains; the narrow
// filters' rho = kNarrowRhoMax x 10^(-i / 2), i = 0..kNarrowSteps.
constexpr int kPlaneRho = 20, kPlaneGain = 20;
constexpr double kNarrowRhoMax = 1e-2;
constexpr int kNarrowSteps = 12;
double narrow_rho(int i) { return kNarrowRhoMax * std::pow(10.0, -0.5 * i); }
std::string narrow_range() { return "rho " + g6(narrow_rho(0)) + " to " + g6(narrow_rho(kNarrowSteps)); }
std::string plane_range() { return "rho " + g6(1.0 / kPlaneRho) + " to 1"; }

// One point of a scan: eqs. 20-21 with margin kSeedMargin and eq. 19's alpha bound over the frequency
// points in `order`, abandoned once the bound cannot exceed alpha_floor; a feasible point beyond the
// scan's best so far becomes its best.
void scan_point(const DesignGrid& grid, const std::vector<std::size_t>& order, double rho, double eta,
                double alpha_floor, SeedScan& out) {
  const double m1 = 1.0 + kSeedMargin;
  ++out.points;
  double a = INFINITY;
  bool ok = true;
  for (std::size_t q = 0; q < order.size() && ok; ++q) {
    const std::size_t k = order[q];
    const cdouble L = loop_with_filter(grid, k, rho, eta);
    const double one_plus = std::abs(1.0 + L);
    ok = std::abs(L + grid.sigma) >= m1 * grid.r_m &&                                  // eq. 20
         !(grid.lambda[k] > 0.0 && m1 * grid.lambda[k] * std::abs(L) > one_plus);  // eq. 21
    if (grid.d[k] > 0.0) a = std::min(a, one_plus / grid.d[k]);                     // eq. 19's bound
    ok = ok && a > alpha_floor;  // cannot beat the floor any more: abandon the point
  }
  if (!ok || !std::isfinite(a)) return;
  ++out.feasible_points;
  if (a > out.alpha_limit) {
    out.found = true;
    out.rho = rho;
    out.eta = eta;
    out.alpha_limit = a;
  }
}
}  // namespace

SeedScan scan_filter_plane(const DesignGrid& grid, const Options& options, double alpha_floor) {
  constexpr int kRho = kPlaneRho, kGain = kPlaneGain;
  constexpr double kGainSpan = 1e4;  // rho / eta from beta to 1e4 beta
  const auto t0 = Clock::now();
  SeedScan out;
  const double m1 = 1.0 + kSeedMargin;
  // Frequency points in the order of the plain loop's eq. 19 bound |1 + L0| / |d| (points with d = 0
  // last): a point that cannot beat alpha_floor is usually abandoned after a few of them (the binding
  // ones sit near the disturbance peaks): 1.25 ms instead of 6.4 ms in grid order on the public case.
  std::vector<std::size_t> order(grid.size());
  std::vector<double> plain(grid.size());
  for (std::size_t k = 0; k < grid.size(); ++k) {
    order[k] = k;
    plain[k] = grid.d[k] > 0.0 ? std::abs(1.0 + grid.L0[k]) / grid.d[k] : INFINITY;
  }
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return plain[a] < plain[b]; });
  for (int i = 1; i <= kRho; ++i) {
    const double rho = static_cast<double>(i) / kRho;
    for (int j = 0; j < kGain; ++j) {
      const double gain = options.beta * m1 * std::pow(kGainSpan, static_cast<double>(j) / (kGain - 1));
      scan_point(grid, order, rho, rho / gain, alpha_floor, out);
    }
  }
  out.time_s = seconds_since(t0);
  return out;
}

SeedScan scan_narrow_filters(const DesignGrid& grid, const Options& options) {
  const auto t0 = Clock::now();
  SeedScan out;
  const double m1 = 1.0 + kSeedMargin;
  std::vector<std::size_t> order(grid.size());
  for (std::size_t k = 0; k < grid.size(); ++k) order[k] = k;
  for (int i = 0; i <= kNarrowSteps; ++i) {
    const double rho = narrow_rho(i);
    for (const double g : {1.0, 10.0, 100.0}) scan_point(grid, order, rho, rho / (options.beta * m1 * g), 0.0, out);
  }
  out.time_s = seconds_since(t0);
  return out;
}

namespace {
// The infeasible verdict where the loop without filter meets eqs. 20-21 (rho = eta = 0, F = 1, is
// allowed by eq. 22): the reason adds that no peak filter found does better than none, with the plain
// loop's alpha, where eq. 19 binds it, and what the search covered (audit, session 9: a case where every
// filter of useful width violates eq. 21 near 15 Hz and the optimum is the loop without filter). Only
// where the search covered every alpha (no user alpha_min: the scans' floor is 0), no filter of the
// plane meets eqs. 20-21 and the narrow filters' best supports no more than the loop without filter
// (the narrow scan ran and gave no second start).
// Called where the loop without filter is known to meet eqs. 20-21 (optimize_alpha).
void explain_no_better_than_none(const DesignGrid& grid, const Options& options, DesignResult& result) {
  if (result.feasible || result.status != DesignStatus::Infeasible || options.alpha_min) return;
  if (!result.seed_scanned || result.seed_scan.feasible_points > 0 || !result.narrow_scanned || result.narrow_seed)
    return;
  double best = INFINITY, f_hz = 0.0;  // eq. 19's binding point of the loop without filter (alpha_plain)
  for (std::size_t k = 0; k < grid.size(); ++k)
    if (grid.d[k] > 0.0) {
      const double a = std::abs(1.0 + grid.L0[k]) / grid.d[k];
      if (a < best) {
        best = a;
        f_hz = grid.freq_hz[k];
      }
    }
  const SeedScan& n = result.narrow_scan;
  const std::string narrow =
      n.found ? "of " + std::to_string(n.points) + " narrower ones (" + narrow_range() + ") " +
                    std::to_string(n.feasible_points) + " do, and the best, (rho, eta) = (" + g6(n.rho) + ", " +
                    g6(n.eta) + "), supports alpha <= " + g12(n.alpha_limit) +
                    ", not more than the loop without filter (x alpha_stop_ratio)"
              : "nor do any of " + std::to_string(n.points) + " narrower ones (" + narrow_range() + ")";
  result.reason += "; the loop without filter meets eqs. 20-21 and supports alpha = " + g12(result.alpha_plain) +
                   " (eq. 19 binding at " + g6(f_hz) + " Hz); none of the plane scan's " +
                   std::to_string(result.seed_scan.points) + " filters (" + plane_range() + ") meets eqs. 20-21; " + narrow +
                   ": no peak filter found does better than none (feasible = false: nothing to apply)";
}
}  // namespace

void optimize_alpha(const DesignGrid& grid, const Options& options, DesignResult& result, const DesignHooks& hooks) {
  options.validate();
  const auto t0 = Clock::now();
  bisect_alpha(grid, options, result, hooks);
  result.alpha_from_start = result.alpha;
  if (!options.global_seed) return;
  // A second start only where the first bisection found a filter, or found none because of its start
  // point: when the loop without filter already violates eq. 20 or 21, the design is infeasible as the
  // paper states it (a peak filter acts near omega only), and the verdict stands.
  if (!result.feasible) {
    const ConstraintCheck plain = check_constraints(grid, 1.0, 1.0, 0.0, 1e-9, options.active_tol);
    if (plain.circle_20.violations > 0 || plain.gershgorin_21.violations > 0) return;
  }
  // The seed must beat the first result (by any amount: the first bisection stops within alpha_stop_ratio
  // of an upper end that a CCP step failed at, which proves nothing about alpha; audit session 10: c05,
  // c11 at 0.98 of alpha* with the scan's best point between alpha and alpha x alpha_stop_ratio) and
  // respect the user's bracket: a given alpha_min stays the lower end (the seed supports more than it,
  // with the margin its linearization needs).
  double floor = result.feasible ? result.alpha : 0.0;
  if (options.alpha_min) floor = std::max(floor, *options.alpha_min * (1.0 + 2.0 * options.constraint_margin + 1e-9));
  result.seed_scan = scan_filter_plane(grid, options, floor);
  result.seed_scanned = true;
  const SeedScan* seed = &result.seed_scan;
  std::string seed_name = "the plane scan's best point";
  if (!result.seed_scan.found) {
    // No filter found and none of the plane's filters beyond the floor, although the loop without
    // filter meets eqs. 20-21 (else the return above): filters narrower than the plane's may still meet
    // them (e.g. where every filter of useful width breaks eq. 21 next to the crossover). A second start
    // from one only if it supports more than the loop without filter (by more than the bisection's
    // resolution, alpha_stop_ratio); else the verdict says that no filter found does better than none.
    if (!result.feasible && result.status == DesignStatus::Infeasible && !options.alpha_min) {
      result.narrow_scan = scan_narrow_filters(grid, options);
      result.narrow_scanned = true;
    }
    if (!(result.narrow_scanned && result.narrow_scan.found &&
          result.narrow_scan.alpha_limit > result.alpha_plain * options.alpha_stop_ratio)) {
      explain_no_better_than_none(grid, options, result);
      result.timings.optimization_s = seconds_since(t0);
      return;
    }
    seed = &result.narrow_scan;
    seed_name = "the narrow-filter scan's best point";
    result.narrow_seed = true;
  }
  Options seeded = options;
  seeded.rho_ini = seed->rho;
  seeded.eta_ini = seed->eta;
  // The bracket starts at what the seed supports, or at the user's alpha_min (an alpha_max still caps it).
  if (!options.alpha_min) seeded.alpha_min.reset();
  DesignResult second;
  second.f_peak_hz = result.f_peak_hz;
  // Its steps follow the first run's in result.steps: the subproblem hook (e.g. --export-cbf file
  // names) sees the same step indices.
  DesignHooks seeded_hooks = hooks;
  if (hooks.on_subproblem) {
    const int offset = static_cast<int>(result.steps.size());
    seeded_hooks.on_subproblem = [&hooks, offset](const Subproblem& sp, int step, int it) {
      hooks.on_subproblem(sp, step + offset, it);
    };
  }
  bisect_alpha(grid, seeded, second, seeded_hooks);
  result.seed_run = true;
  // Every step of both runs is listed (the second run's phases prefixed "seed "), and counted.
  for (AlphaStep st : second.steps) {
    st.phase = "seed " + st.phase;
    result.steps.push_back(st);
  }
  result.bisection_steps += second.bisection_steps;
  result.ccp_iterations_total += second.ccp_iterations_total;
  result.solver_failures += second.solver_failures;
  result.timings.solver_s += second.timings.solver_s;
  const std::string seed_txt = "(rho, eta) = (" + g6(seeded.rho_ini) + ", " + g6(seeded.eta_ini) + ")";
  // The result is the better of the two bisections' filters (CCP points: they end on the constraints
  // that bind them), or the seed point itself where it supports more than both by more than the
  // bisection's resolution (alpha_stop_ratio) or the bisection from it failed. A warning where the gain
  // over the first bisection exceeds that resolution or the second bisection failed.
  const double first_alpha = result.feasible ? result.alpha : 0.0;
  const double ccp_best = std::max(first_alpha, second.feasible ? second.alpha : 0.0);
  const bool take_point = !second.feasible || seed->alpha_limit > ccp_best * options.alpha_stop_ratio;
  const bool significant = std::max(ccp_best, take_point ? seed->alpha_limit : 0.0) >
                           first_alpha * options.alpha_stop_ratio;
  const std::string from_start =
      result.feasible ? "stopped at alpha " + g6(result.alpha) + " (a local optimum of the CCP)"
                      : "found no filter (" + result.reason + ")";
  if (!take_point && second.feasible && second.alpha > first_alpha) {
    result.seed_used = true;
    if (significant)
      result.warnings.push_back("the bisection from (rho_ini, eta_ini) " + from_start + "; " + seed_name + " " +
                                seed_txt + " supports alpha " + g6(seed->alpha_limit) +
                                ", and the bisection from it reached alpha " + g6(second.alpha));
    for (const std::string& w : second.warnings) result.warnings.push_back("seed run: " + w);
    result.status = second.status;
    result.feasible = true;
    result.reason.clear();
    result.alpha = second.alpha;
    result.alpha_bisection = second.alpha_bisection;
    result.alpha_ng = second.alpha_ng;
    result.alpha_lo = second.alpha_lo;
    result.alpha_hi = second.alpha_hi;
    result.filter.rho = second.filter.rho;
    result.filter.eta = second.filter.eta;
    result.check = second.check;
    result.active = second.active;
    result.margins = second.margins;
  } else if (!take_point) {
    // The second bisection ended no higher and the seed point is within the resolution of the first
    // result: the first bisection's filter stays.
  } else {
    // The seed point itself, at its alpha bound (eq. 19 binding), checked directly, not improved by the
    // CCP: where the bisection from it found no filter (from a feasible start point: its lower end's
    // SOCPs failed, as a CCP step keeps the current point feasible) or ended lower by more than the
    // bisection's resolution.
    result.seed_point_used = true;
    if (!second.feasible)
      result.warnings.push_back("the bisection from (rho_ini, eta_ini) " + from_start + "; from " + seed_name +
                                " " + seed_txt + " it found none either (" + second.reason +
                                "): the design is that point itself at the alpha it supports, " +
                                g6(seed->alpha_limit) + " (eqs. 19-22 checked directly; not optimized by the CCP)");
    else if (significant)
      result.warnings.push_back("the bisection from (rho_ini, eta_ini) " + from_start + "; " + seed_name + " " +
                                seed_txt + " supports alpha " + g6(seed->alpha_limit) +
                                " and the bisection from it no more (" + g6(second.alpha) +
                                "): the design is that point itself (eqs. 19-22 checked directly)");
    for (const std::string& w : second.warnings) result.warnings.push_back("seed run: " + w);
    result.alpha_ng = 0.0;
    result.alpha_lo = second.alpha_lo;
    result.alpha_hi = second.alpha_hi;
    set_verified_filter(grid, options, seed->rho, seed->eta, 0.0, result);  // at the alpha it supports
    result.alpha_bisection = 0.0;  // no bisection accepted this filter
  }
  result.timings.optimization_s = seconds_since(t0);
}

DesignResult design_peak_filter(const DesignInput& in, const Options& options, const DesignHooks& hooks) {
  options.validate();
  const auto t0 = Clock::now();
  if (in.axis < 0 || in.axis >= kNumAxes) throw std::invalid_argument("design: axis index out of range");
  const std::size_t n = in.plant.size();
  if (n < 3 || in.plant.P.size() != n) throw std::invalid_argument("design: the plant FRF needs >= 3 points");
  if (in.controller.size() != n || in.controller.C.size() != n)
    throw std::invalid_argument("design: controller and plant have different numbers of frequency points");
  for (std::size_t k = 0; k < n; ++k)
    if (std::abs(in.controller.freq_hz[k] - in.plant.freq_hz[k]) > kGridRelativeTolerance * in.plant.freq_hz[k])
      throw std::invalid_argument("design: controller frequency point " + std::to_string(k + 1) + " differs from the plant's");
  if (in.errors.regions.empty()) throw std::invalid_argument("design: the error record has no regions");

  DesignResult result;
  result.axis = in.axis;
  auto t = Clock::now();
  const RegionSpectra spectra = region_spectra_at(in.errors, in.plant.freq_hz);
  const std::vector<Vec6> e_avg = average_amplitude(spectra);
  DisturbanceSpectrum dist;
  if (in.disturbance) {
    dist = *in.disturbance;
    if (dist.size() != n) throw std::invalid_argument("design: disturbance spectrum and plant have different grids");
  } else {
    dist = estimate_disturbance(in.plant, in.controller, spectra);  // eq. 10
  }
  result.timings.spectra_s = seconds_since(t);

  double omega = 0.0;
  if (in.omega_rad_s) {
    omega = *in.omega_rad_s;
    result.omega_given = true;
    result.f_peak_hz = omega / (2.0 * M_PI);
  } else {
    const PeakEstimate peak = find_peak(in.plant.freq_hz, e_avg, in.axis, options.peak_band_hz);
    omega = peak.omega_rad_s;
    result.f_peak_hz = peak.f_hz;
    // A coarse FRF grid can step over the error spectrum's largest line: say so (the design itself, like
    // the paper's, works on the FRF points; eq. 19 is then not checked where that line is).
    result.between_points = check_between_points(in.errors, in.plant.freq_hz, e_avg, in.axis, options.peak_band_hz);
    const std::size_t k = peak.index;
    const double f_lo = in.plant.freq_hz[k > 0 ? k - 1 : k], f_hi = in.plant.freq_hz[k + 1 < n ? k + 1 : k];
    if (result.between_points.amplitude > kBetweenPointsFactor * peak.amplitude &&
        !(result.between_points.f_hz > f_lo && result.between_points.f_hz < f_hi))
      result.warnings.push_back(
          "the FRF grid is too coarse for the error spectrum: between FRF points the averaged |e| reaches " +
          g6(result.between_points.amplitude) + " at " + g6(result.between_points.f_hz) +
          " Hz, above the largest value on the FRF points (" + g6(peak.amplitude) + " at " + g6(peak.f_hz) +
          " Hz, where the filter is placed); measure the FRF more finely there or give --omega");
  }
  // FFT-bin cross-check, limited to the FRF grid (where the exact search looks).
  std::array<double, 2> band = {in.plant.freq_hz.front(), in.plant.freq_hz.back()};
  if (options.peak_band_hz) band = {std::max(band[0], (*options.peak_band_hz)[0]), std::min(band[1], (*options.peak_band_hz)[1])};
  result.bin_peaks_hz = region_bin_peaks_hz(in.errors, in.axis, band);
  t = Clock::now();
  const DesignGrid grid = make_design_grid(in.plant, in.controller, dist, in.axis, omega, options);
  result.timings.grid_s = seconds_since(t);

  optimize_alpha(grid, options, result, hooks);
  result.margins_plain = loop_margins(grid, 1.0, 1.0);

  if (hooks.predict_rms) {
    t = Clock::now();
    result.rms_without = pooled_rms(in.errors);
    if (result.feasible) {
      Eq29Predictor predictor(in.plant, in.controller);
      result.rms_with = pooled_rms(predictor.predict(in.errors, in.axis, result.filter));
    }
    result.timings.prediction_s = seconds_since(t);
  }
  result.timings.total_s = seconds_since(t0);
  return result;
}

std::string DesignResult::brief_report() const {
  std::ostringstream s;
  s.precision(6);
  s << to_string(status) << ": axis " << axis_name(axis) << ", omega " << filter.omega_rad_s << " rad/s (" << f_peak_hz
    << " Hz), ";
  if (feasible)
    s << "rho " << filter.rho << ", eta " << filter.eta << ", alpha " << alpha
      << (alpha_ng > 0.0 ? " (bisection: no filter found at " + g6(alpha_ng) + ")" : std::string());
  else
    s << reason;
  s << "; " << bisection_steps << " alpha steps, " << ccp_iterations_total << " SOCPs, " << timings.total_s * 1e3
    << " ms";
  return s.str();
}

std::string DesignResult::full_report() const {
  std::ostringstream s;
  s.precision(6);
  s << "status            " << to_string(status) << (reason.empty() ? "" : " - " + reason) << "\n";
  s << "axis              " << axis_name(axis) << "\n";
  s << "omega             " << filter.omega_rad_s << " rad/s = " << f_peak_hz << " Hz" << (omega_given ? " (given)" : " (peak of averaged error spectrum)") << "\n";
  s << "FFT-bin peaks     ";
  for (double f : bin_peaks_hz) s << f << " Hz  ";
  s << "(per region, bin spacing 1/(N T))\n";
  s << "rho, eta          " << filter.rho << ", " << filter.eta << "  (peak gain rho/eta = "
    << (filter.eta > 0 ? filter.rho / filter.eta : INFINITY) << ")\n";
  s << "alpha             " << alpha << " 1/unit (eq. 19 bound of the filter); bisection accepted " << alpha_bisection
    << ", its CCP found no filter at " << alpha_ng << " (0: none tried); bracket [" << alpha_lo << ", " << alpha_hi << "]\n";
  s << "alpha plain/init  " << alpha_plain << " (no filter), " << alpha_initial << " (initial filter)\n";
  s << "initial point     " << (initial_point_feasible ? "feasible" : "NOT feasible") << " - " << initial_point_report << "\n";
  s << "gershgorin band   ";
  if (f_c_hz) s << gershgorin_lo_hz << " .. " << gershgorin_hi_hz << " Hz (f_c = " << *f_c_hz << " Hz)\n";
  else s << "not applied (no gain crossover)\n";
  s << "iterations        " << bisection_steps << " alpha steps, " << ccp_iterations_total << " SOCPs, " << solver_failures << " solver failures\n";
  for (const auto& st : steps)
    s << "  " << st.phase << " alpha " << st.alpha << ": " << to_string(st.outcome) << ", rho " << st.rho << ", eta " << st.eta
      << ", " << st.ccp_iterations << " CCP it" << (st.ccp_converged || st.outcome != CcpOutcome::Feasible ? "" : " (not converged)") << (st.note.empty() ? "" : " - " + st.note) << "\n";
  s << "plane scan        ";
  if (!seed_scanned) s << "not run";
  else {
    s << seed_scan.points << " points in " << seed_scan.time_s * 1e3 << " ms, " << seed_scan.feasible_points << " feasible beyond alpha "
      << alpha_from_start;
    if (seed_scan.found)
      s << "; best (rho, eta) = (" << seed_scan.rho << ", " << seed_scan.eta << ") supports alpha " << seed_scan.alpha_limit
        << "; second bisection " << (seed_used ? "used" : seed_point_used && !narrow_seed ? "not better, the point itself is the design" : "not better");
  }
  s << " (alpha from (rho_ini, eta_ini): " << alpha_from_start << ")\n";
  if (narrow_scanned) {
    s << "narrow scan       " << narrow_scan.points << " filters (" << narrow_range() << ") in " << narrow_scan.time_s * 1e3
      << " ms, " << narrow_scan.feasible_points << " meeting eqs. 20-22";
    if (narrow_scan.found)
      s << "; best (rho, eta) = (" << narrow_scan.rho << ", " << narrow_scan.eta << ") supports alpha "
        << narrow_scan.alpha_limit << " (without filter " << alpha_plain << ")";
    s << "; second bisection from it "
      << (narrow_seed ? (seed_used ? "used" : seed_point_used ? "not better, the point itself is the design" : "not better") : "not run")
      << "\n";
  }
  s << "check (eqs 19-22) " << check.violation_summary() << "; worst g: eq19 " << check.ws_19.worst << " @ " << check.ws_19.worst_f_hz
    << " Hz, eq20 " << check.circle_20.worst << " @ " << check.circle_20.worst_f_hz << " Hz, eq21 " << check.gershgorin_21.worst << " @ "
    << check.gershgorin_21.worst_f_hz << " Hz, eq22 " << check.params_22 << "\n";
  s << "active            ";
  for (const auto& a : active) s << a.family << (a.f_hz > 0 ? " @ " + g6(a.f_hz) + " Hz" : "") << " (" << a.value << ")  ";
  s << "\n";
  auto margins_line = [&](const Margins& m) {
    std::ostringstream o;
    o.precision(5);
    o << "GM " << (m.gain_margin_db ? g6(*m.gain_margin_db) + " dB" : "n/a") << ", PM "
      << (m.phase_margin_deg ? g6(*m.phase_margin_deg) + " deg" : "n/a") << ", min circle distance " << m.min_circle_distance
      << " @ " << m.min_circle_distance_f_hz << " Hz, min |1+L| " << m.modulus_margin;
    return o.str();
  };
  s << "margins (filter)  " << margins_line(margins) << "\n";
  s << "margins (plain)   " << margins_line(margins_plain) << "\n";
  if (rms_without) {
    s << "predicted RMS     ";
    for (int a = 0; a < kNumAxes; ++a)
      s << axis_name(a) << " " << (*rms_without)(a) << " -> " << (rms_with ? g6((*rms_with)(a)) : std::string("-")) << "  ";
    s << "(eq. 29)\n";
  }
  for (const auto& w : warnings) s << "warning           " << w << "\n";
  s << "timings           total " << timings.total_s * 1e3 << " ms (spectra " << timings.spectra_s * 1e3 << ", grid "
    << timings.grid_s * 1e3 << ", optimization " << timings.optimization_s * 1e3 << " of which solver " << timings.solver_s * 1e3
    << ", prediction " << timings.prediction_s * 1e3 << ")\n";
  return s.str();
}

}  // namespace scantwin::designer
