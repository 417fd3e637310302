#include "designer/core/design.h"

#include <algorithm>
#include <chrono>
#include <ctime>
#include <cmath>
#include <exception>
#include <future>
#include <sstream>
#include <system_error>
#include <stdexcept>
#include <vector>

#include "designer/core/disturbance.h"
#include "designer/core/prediction.h"
#include "designer/core/spectra.h"
#include "designer/core/version.h"
#include "twin/format.h"

namespace scantwin::designer {



const char* to_string(DesignStatus status) {
  return enum_name(status, {"feasible", "infeasible", "solver_failure"});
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
  const int step_index = static_cast<int>(result.iterations.steps.size());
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
  result.iterations.steps.push_back(s);
  ++result.iterations.alpha_steps;
  result.iterations.socp_total += s.ccp_iterations;
  result.timings.solver_s += storage.solve_time_s;
  if (storage.solver_trouble) {
    ++result.iterations.solver_failures;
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
  result.reason.clear();
  // alpha: what the filter supports (eq. 19's closed-form bound less a relative 1e-12, so that eq. 19
  // holds strictly despite rounding in any re-evaluation; at least the accepted alpha).
  result.alpha.bisection = alpha;
  const double own = alpha_limit(grid, rho, eta) * (1.0 - 1e-12);
  result.alpha.value = std::isfinite(own) && own > alpha ? own : alpha;
  result.filter.rho = rho;
  result.filter.eta = eta;
  result.constraints.check = check_constraints(grid, rho, eta, result.alpha.value, 1e-9, options.active_tol);
  if (!result.constraints.check.holds())
    throw std::logic_error("design: accepted filter fails the direct constraint check: " +
                           result.constraints.check.violation_summary());
  result.constraints.active.clear();
  for (const FamilyCheck* f : {&result.constraints.check.ws_19, &result.constraints.check.circle_20, &result.constraints.check.gershgorin_21})
    for (const auto& [f_hz, v] : f->active) result.constraints.active.push_back({f->name, f_hz, v});
  if (std::abs(grid.beta * eta - rho) <= options.active_tol * rho)
    result.constraints.active.push_back({"params_22_rho_eq_beta_eta", 0.0, grid.beta * eta - rho});
  if (rho >= 1.0 - options.active_tol) result.constraints.active.push_back({"params_22_rho_eq_1", 0.0, rho - 1.0});
  result.constraints.margins = loop_margins(grid, rho, eta);
}

// The grid's facts the result reports, and the alphas the loop without filter and the initial filter
// support (closed form).
void record_grid(const DesignGrid& grid, const Options& options, DesignResult& result) {
  result.axis = grid.axis;
  result.filter.omega_rad_s = grid.omega_rad_s;
  if (result.peak.f_hz == 0.0) result.peak.f_hz = grid.omega_rad_s / (2.0 * M_PI);
  result.gershgorin.f_c_hz = grid.f_c_hz;
  result.gershgorin.lo_hz = grid.band_lo_hz;
  result.gershgorin.hi_hz = grid.band_hi_hz;
  if (!grid.f_c_hz)
    result.warnings.push_back("|P_ll C_l| has no gain crossover on the FRF grid: the Gershgorin condition (eq. 21) is not applied");
  result.alpha.plain = alpha_limit(grid, 1.0, 1.0);  // F = 1 when rho = eta
  result.alpha.initial = alpha_limit(grid, options.rho_ini, options.eta_ini);
  if (!std::isfinite(result.alpha.initial))
    throw std::invalid_argument("the disturbance spectrum of the designed axis is zero at every FRF point");
}

// Lower end of the bracket (result.alpha.lo) and the initial point's feasibility there (eqs. 20-22;
// eq. 19 at alpha_lo), returned.
ConstraintCheck set_lower_end(const DesignGrid& grid, const Options& options, DesignResult& result) {
  const double rho0 = options.rho_ini, eta0 = options.eta_ini;
  const double m = options.constraint_margin;
  double alpha_lo = options.alpha_min ? *options.alpha_min : result.alpha.initial / (1.0 + 2.0 * m + 1e-9);
  if (!options.alpha_min && options.alpha_max && alpha_lo >= *options.alpha_max) alpha_lo = *options.alpha_max / 2.0;
  result.alpha.lo = alpha_lo;
  const ConstraintCheck init = check_constraints(grid, rho0, eta0, alpha_lo, 1e-9, options.active_tol);
  result.initial_point.feasible = init.holds();
  result.initial_point.report = "initial filter (rho_ini, eta_ini) = (" + g6(rho0) + ", " + g6(eta0) + ") at alpha = " +
                                g6(alpha_lo) + ": " + init.violation_summary() + "; it supports alpha <= " +
                                g6(result.alpha.initial) + " (eq. 19)";
  if (!result.initial_point.feasible)
    result.warnings.push_back("the initial point is NOT feasible: " + result.initial_point.report +
                              "; the CCP is tried from it anyway (its solutions satisfy eqs. 19-22 by construction)");
  return init;
}

// The verdict where the CCP found no filter at the lower end: status, the one-line reason (what
// fails: the loop without filter, the initial filter, or eq. 19), and the start point's evaluation.
void set_no_filter(const DesignGrid& grid, const Options& options, const CcpResult& ccp, const ConstraintCheck& init,
                   DesignResult& result) {
  const double rho0 = options.rho_ini, eta0 = options.eta_ini, alpha_lo = result.alpha.lo;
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
    why = "eq. 19 cannot be met (the initial filter supports alpha <= " + g6(result.alpha.initial) + ")";
  }
  if (result.status == DesignStatus::Infeasible)
    result.reason = "no peak filter satisfies the constraints at alpha = " + g6(alpha_lo) + " (lower end): " + why;
  else
    result.reason = "SOCP solver failed at the lower end alpha = " + g6(alpha_lo) + ": " + ccp.note + " (" + why + ")";
  result.alpha.value = 0.0;
  result.filter.rho = rho0;
  result.filter.eta = eta0;
  result.constraints.check = check_constraints(grid, rho0, eta0, alpha_lo, 1e-9, options.active_tol);
  result.constraints.margins = loop_margins(grid, rho0, eta0);
}

// The bisection's state: the largest alpha accepted (ok, with its filter) and the smallest where the
// CCP found no filter (ng; ng_tested: a CCP failed there, not only the user's alpha_max).
struct Bracket {
  double ok = 0.0, ng = 0.0;
  double rho = 0.0, eta = 0.0;
  bool ng_tested = false;
};

// One CCP at alpha, started from the bracket's filter: accepted (ok and the filter move, true) or the
// new ng (false).
bool try_alpha(const DesignGrid& grid, const Options& options, DesignResult& result, const DesignHooks& hooks,
               const std::string& phase, double alpha, Bracket& b) {
  CcpResult ccp;
  run_step(grid, options, result, hooks, phase, alpha, b.rho, b.eta, ccp);
  if (ccp.outcome == CcpOutcome::Feasible) {
    b.ok = alpha;
    b.rho = ccp.rho;
    b.eta = ccp.eta;
    return true;
  }
  b.ng = alpha;
  b.ng_tested = true;
  return false;
}

// Upper end of the bracket: the user's alpha_max, else doubling from the lower end until a CCP fails.
void find_upper_end(const DesignGrid& grid, const Options& options, DesignResult& result, const DesignHooks& hooks,
                    Bracket& b) {
  if (options.alpha_max) {
    b.ng = *options.alpha_max;
    return;
  }
  double a = b.ok;
  for (int i = 0; i < options.max_bracket_doublings; ++i) {
    a *= 2.0;
    if (!try_alpha(grid, options, result, hooks, "upper", a, b)) return;
  }
  b.ng = a;
  result.warnings.push_back("no infeasible alpha found after " + std::to_string(options.max_bracket_doublings) +
                            " doublings; alpha is limited by the search");
}

// The paper's procedure: bisection on alpha from (options.rho_ini, options.eta_ini), each CCP started from
// the last accepted (rho, eta) (optimize_alpha adds the plane scan's second start).
void bisect_alpha(const DesignGrid& grid, const Options& options, DesignResult& result, const DesignHooks& hooks) {
  const auto t0 = Clock::now();
  record_grid(grid, options, result);
  const ConstraintCheck init = set_lower_end(grid, options, result);
  CcpResult ccp;
  run_step(grid, options, result, hooks, "lower", result.alpha.lo, options.rho_ini, options.eta_ini, ccp);
  if (ccp.outcome != CcpOutcome::Feasible) {
    set_no_filter(grid, options, ccp, init, result);
    result.timings.optimization_s = seconds_since(t0);
    return;
  }
  Bracket b;
  b.ok = result.alpha.lo;
  b.rho = ccp.rho;
  b.eta = ccp.eta;
  find_upper_end(grid, options, result, hooks, b);
  result.alpha.hi = b.ng;
  for (int steps = 0; b.ng > b.ok && b.ng / b.ok > options.alpha_stop_ratio && steps < options.max_bisection_steps;
       ++steps)
    try_alpha(grid, options, result, hooks, "bisection", 0.5 * (b.ok + b.ng), b);  // arithmetic midpoint
  if (options.alpha_max && !b.ng_tested && try_alpha(grid, options, result, hooks, "alpha_max", *options.alpha_max, b))
    result.warnings.push_back("alpha_max = " + g6(*options.alpha_max) +
                              " is feasible: the bracket limits alpha (raise alpha_max)");
  result.alpha.ng = b.ng_tested ? b.ng : 0.0;
  set_verified_filter(grid, options, b.rho, b.eta, b.ok, result);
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
  out.scanned = true;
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
  out.scanned = true;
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
// loop's alpha, where eq. 19 binds it, and what the search covered (e.g. where every filter of useful width
// violates eq. 21 next to the crossover and the optimum is the loop without filter). Only
// where the search covered every alpha (no user alpha_min: the scans' floor is 0), no filter of the
// plane meets eqs. 20-21 and the narrow filters' best supports no more than the loop without filter
// (the narrow scan ran and gave no second start).
// Called where the loop without filter is known to meet eqs. 20-21 (optimize_alpha).
void explain_no_better_than_none(const DesignGrid& grid, const Options& options, DesignResult& result) {
  if (result.feasible() || result.status != DesignStatus::Infeasible || options.alpha_min) return;
  const SecondStartSummary& ss = result.second_start;
  if (!ss.plane.scanned || ss.plane.feasible_points > 0 || !ss.narrow.scanned || ss.from_narrow()) return;
  double best = INFINITY, f_hz = 0.0;  // eq. 19's binding point of the loop without filter (alpha_plain)
  for (std::size_t k = 0; k < grid.size(); ++k)
    if (grid.d[k] > 0.0) {
      const double a = std::abs(1.0 + grid.L0[k]) / grid.d[k];
      if (a < best) {
        best = a;
        f_hz = grid.freq_hz[k];
      }
    }
  const SeedScan& n = result.second_start.narrow;
  const std::string narrow =
      n.found ? "of " + std::to_string(n.points) + " narrower ones (" + narrow_range() + ") " +
                    std::to_string(n.feasible_points) + " do, and the best, (rho, eta) = (" + g6(n.rho) + ", " +
                    g6(n.eta) + "), supports alpha <= " + g12(n.alpha_limit) +
                    ", not more than the loop without filter (x alpha_stop_ratio)"
              : "nor do any of " + std::to_string(n.points) + " narrower ones (" + narrow_range() + ")";
  result.reason += "; the loop without filter meets eqs. 20-21 and supports alpha = " + g12(result.alpha.plain) +
                   " (eq. 19 binding at " + g6(f_hz) + " Hz); none of the plane scan's " +
                   std::to_string(result.second_start.plane.points) + " filters (" + plane_range() + ") meets eqs. 20-21; " + narrow +
                   ": no peak filter found does better than none (feasible = false: nothing to apply)";
}
// Whether a second start may change the verdict: where the first bisection found a filter, or found
// none because of its start point. When the loop without filter already violates eq. 20 or 21, the
// design is infeasible as the paper states it (a peak filter acts near omega only).
bool second_start_applies(const DesignGrid& grid, const Options& options, const DesignResult& result) {
  if (!options.global_seed) return false;
  if (result.feasible()) return true;
  const ConstraintCheck plain = check_constraints(grid, 1.0, 1.0, 0.0, 1e-9, options.active_tol);
  return plain.circle_20.violations == 0 && plain.gershgorin_21.violations == 0;
}

// The scans for a second start (result.second_start.plane, .narrow); the seed, or nullptr (outcome
// NoSeed, the verdict explained) where none beats the first result. `name` says which scan found it.
const SeedScan* find_seed(const DesignGrid& grid, const Options& options, DesignResult& result, std::string& name) {
  SecondStartSummary& ss = result.second_start;
  // The seed must beat the first result (by any amount: the first bisection stops within
  // alpha_stop_ratio of an upper end that a CCP step failed at, which proves nothing about alpha) and
  // respect the user's bracket: a given alpha_min stays the lower end (the seed supports more than it,
  // with the margin its linearization needs).
  double floor = result.feasible() ? result.alpha.value : 0.0;
  if (options.alpha_min) floor = std::max(floor, *options.alpha_min * (1.0 + 2.0 * options.constraint_margin + 1e-9));
  ss.plane = scan_filter_plane(grid, options, floor);
  name = "the plane scan's best point";
  if (ss.plane.found) return &ss.plane;
  // No filter found and none of the plane's filters beyond the floor, although the loop without
  // filter meets eqs. 20-21: filters narrower than the plane's may still meet them (e.g. where every
  // filter of useful width breaks eq. 21 next to the crossover). A second start from one only if it
  // supports more than the loop without filter (by more than the bisection's resolution,
  // alpha_stop_ratio); else the verdict says that no filter found does better than none.
  if (!result.feasible() && result.status == DesignStatus::Infeasible && !options.alpha_min)
    ss.narrow = scan_narrow_filters(grid, options);
  if (ss.narrow.scanned && ss.narrow.found && ss.narrow.alpha_limit > result.alpha.plain * options.alpha_stop_ratio) {
    name = "the narrow-filter scan's best point";
    return &ss.narrow;
  }
  ss.outcome = SecondStart::NoSeed;
  explain_no_better_than_none(grid, options, result);
  return nullptr;
}

// The bisection from the seed. Its steps follow the first run's in result.iterations (phases prefixed
// "seed "), and the subproblem hook (e.g. --export-cbf file names) sees the same step indices.
DesignResult bisect_from_seed(const DesignGrid& grid, const Options& options, const SeedScan& seed,
                              const DesignHooks& hooks, DesignResult& result) {
  Options seeded = options;
  seeded.rho_ini = seed.rho;
  seeded.eta_ini = seed.eta;
  // The bracket starts at what the seed supports, or at the user's alpha_min (an alpha_max still caps it).
  if (!options.alpha_min) seeded.alpha_min.reset();
  DesignResult second;
  second.peak.f_hz = result.peak.f_hz;
  DesignHooks seeded_hooks = hooks;
  if (hooks.on_subproblem) {
    const int offset = static_cast<int>(result.iterations.steps.size());
    seeded_hooks.on_subproblem = [&hooks, offset](const Subproblem& sp, int step, int it) {
      hooks.on_subproblem(sp, step + offset, it);
    };
  }
  bisect_alpha(grid, seeded, second, seeded_hooks);
  for (AlphaStep st : second.iterations.steps) {
    st.phase = "seed " + st.phase;
    result.iterations.steps.push_back(st);
  }
  result.iterations.alpha_steps += second.iterations.alpha_steps;
  result.iterations.socp_total += second.iterations.socp_total;
  result.iterations.solver_failures += second.iterations.solver_failures;
  result.timings.solver_s += second.timings.solver_s;
  return second;
}

// The result after the second bisection: the better of the two bisections' filters (CCP points: they
// end on the constraints that bind them), or the seed point itself where it supports more than both by
// more than the bisection's resolution (alpha_stop_ratio) or the bisection from it failed. A warning
// where the gain over the first bisection exceeds that resolution or the second bisection failed.
void choose_result(const DesignGrid& grid, const Options& options, const SeedScan& seed, const std::string& seed_name,
                   const DesignResult& second, DesignResult& result) {
  const std::string seed_txt = "(rho, eta) = (" + g6(seed.rho) + ", " + g6(seed.eta) + ")";
  const double first_alpha = result.feasible() ? result.alpha.value : 0.0;
  const double ccp_best = std::max(first_alpha, second.feasible() ? second.alpha.value : 0.0);
  const bool take_point = !second.feasible() || seed.alpha_limit > ccp_best * options.alpha_stop_ratio;
  const bool significant = std::max(ccp_best, take_point ? seed.alpha_limit : 0.0) >
                           first_alpha * options.alpha_stop_ratio;
  const std::string from_start =
      result.feasible() ? "stopped at alpha " + g6(result.alpha.value) + " (a local optimum of the CCP)"
                        : "found no filter (" + result.reason + ")";
  const std::string found = "the bisection from (rho_ini, eta_ini) " + from_start + "; ";
  if (!take_point && !(second.feasible() && second.alpha.value > first_alpha)) {
    // The second bisection ended no higher and the seed point is within the resolution of the first
    // result: the first bisection's filter stays.
    result.second_start.outcome = SecondStart::FirstKept;
    return;
  }
  if (!take_point) {
    result.second_start.outcome = SecondStart::BisectionUsed;
    if (significant)
      result.warnings.push_back(found + seed_name + " " + seed_txt + " supports alpha " + g6(seed.alpha_limit) +
                                ", and the bisection from it reached alpha " + g6(second.alpha.value));
    for (const std::string& w : second.warnings) result.warnings.push_back("seed run: " + w);
    result.status = second.status;
    result.reason.clear();
    const AlphaSummary first = result.alpha;
    result.alpha = second.alpha;
    result.alpha.plain = first.plain;      // of the loop without filter: the same grid
    result.alpha.initial = first.initial;  // of (rho_ini, eta_ini), not of the seed
    result.filter = second.filter;
    result.constraints.check = second.constraints.check;
    result.constraints.active = second.constraints.active;
    result.constraints.margins = second.constraints.margins;
    return;
  }
  // The seed point itself, at its alpha bound (eq. 19 binding), checked directly, not improved by the
  // CCP: where the bisection from it found no filter (from a feasible start point: its lower end's
  // SOCPs failed, as a CCP step keeps the current point feasible) or ended lower by more than the
  // bisection's resolution.
  result.second_start.outcome = SecondStart::SeedPointUsed;
  if (!second.feasible())
    result.warnings.push_back(found + "from " + seed_name + " " + seed_txt + " it found none either (" +
                              second.reason + "): the design is that point itself at the alpha it supports, " +
                              g6(seed.alpha_limit) + " (eqs. 19-22 checked directly; not optimized by the CCP)");
  else if (significant)
    result.warnings.push_back(found + seed_name + " " + seed_txt + " supports alpha " + g6(seed.alpha_limit) +
                              " and the bisection from it no more (" + g6(second.alpha.value) +
                              "): the design is that point itself (eqs. 19-22 checked directly)");
  for (const std::string& w : second.warnings) result.warnings.push_back("seed run: " + w);
  result.alpha.ng = 0.0;
  result.alpha.lo = second.alpha.lo;
  result.alpha.hi = second.alpha.hi;
  set_verified_filter(grid, options, seed.rho, seed.eta, 0.0, result);  // at the alpha it supports
  result.alpha.bisection = 0.0;  // no bisection accepted this filter
}
}  // namespace

void extend_to_cascade(const DesignGrid& grid, const Options& options, DesignResult& result) {
  if (!result.feasible()) throw std::invalid_argument("extend_to_cascade: the single design found no filter");
  const auto t0 = Clock::now();
  CascadeSummary c = design_cascade(grid, result.filter, result.alpha.value, options);
  // The result describes the cascade: its first section (the paper's filter, maybe tuned), its alpha,
  // its direct check, active constraints and margins.
  const FilterSection& first = c.sections.front();
  result.filter = first.as_peak();
  result.alpha.value = c.alpha;
  result.constraints.check = check_cascade(grid, c.sections, c.alpha, 1e-9, options.active_tol);
  if (!result.constraints.check.holds())
    throw std::logic_error("design: the cascade fails the direct constraint check: " +
                           result.constraints.check.violation_summary());
  result.constraints.active.clear();
  for (const FamilyCheck* f : {&result.constraints.check.ws_19, &result.constraints.check.circle_20,
                               &result.constraints.check.gershgorin_21})
    for (const auto& [f_hz, v] : f->active) result.constraints.active.push_back({f->name, f_hz, v});
  result.constraints.margins = loop_margins_of(grid, cascade_loop(grid, c.sections));
  for (const std::string& n : c.notes) result.warnings.push_back("cascade: " + n);
  result.cascade = std::move(c);
  result.timings.optimization_s += seconds_since(t0);
}

void optimize_alpha(const DesignGrid& grid, const Options& options, DesignResult& result, const DesignHooks& hooks) {
  options.validate();
  const auto t0 = Clock::now();
  bisect_alpha(grid, options, result, hooks);
  result.second_start.alpha_from_start = result.alpha.value;
  if (!second_start_applies(grid, options, result)) return;
  std::string seed_name;
  if (const SeedScan* seed = find_seed(grid, options, result, seed_name)) {
    const DesignResult second = bisect_from_seed(grid, options, *seed, hooks, result);
    choose_result(grid, options, *seed, seed_name, second, result);
  }
  result.timings.optimization_s = seconds_since(t0);
}

namespace {
// The caller's mistakes design_peak_filter throws for (before any work).
void check_design_input(const DesignInput& in, int axis, const Options& options) {
  options.validate();
  if (axis < 0 || axis >= kNumAxes) throw std::invalid_argument("design: axis index out of range");
  const std::size_t n = in.plant.size();
  if (n < 3 || in.plant.P.size() != n) throw std::invalid_argument("design: the plant FRF needs >= 3 points");
  if (in.controller.size() != n || in.controller.C.size() != n)
    throw std::invalid_argument("design: controller and plant have different numbers of frequency points");
  for (std::size_t k = 0; k < n; ++k)
    if (std::abs(in.controller.freq_hz[k] - in.plant.freq_hz[k]) > kGridRelativeTolerance * in.plant.freq_hz[k])
      throw std::invalid_argument("design: controller frequency point " + std::to_string(k + 1) + " differs from the plant's");
  if (in.errors.regions.empty()) throw std::invalid_argument("design: the error record has no regions");
  if (in.disturbance && in.disturbance->size() != n)
    throw std::invalid_argument("design: disturbance spectrum and plant have different grids");
}

// CPU seconds of the calling thread (0 where the clock is not available).
double thread_cpu_s() {
  timespec t{};
  if (clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t) != 0) return 0.0;
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

// What every axis' design shares: the error spectra at the FRF points (all six axes), their average
// and the disturbance estimate (eq. 10, or the given one). design_axes computes it once.
struct SharedSpectra {
  RegionSpectra spectra;
  std::vector<Vec6> e_avg;
  DisturbanceSpectrum dist;
  double seconds = 0.0;
};
SharedSpectra shared_spectra(const DesignInput& in) {
  const auto t = Clock::now();
  SharedSpectra s;
  s.spectra = region_spectra_at(in.errors, in.plant.freq_hz);
  s.e_avg = average_amplitude(s.spectra);
  s.dist = in.disturbance ? *in.disturbance : estimate_disturbance(in.plant, in.controller, s.spectra);  // eq. 10
  s.seconds = seconds_since(t);
  return s;
}

// design_peak_filter for `axis` (omega_given: the peak frequency, else found) on shared spectra.
DesignResult design_with_spectra(const DesignInput& in, int axis, const std::optional<double>& omega_given,
                                 const Options& options, const DesignHooks& hooks, const SharedSpectra& shared) {
  const auto t0 = Clock::now();
  const double cpu0 = thread_cpu_s();
  const std::size_t n = in.plant.size();
  DesignResult result;
  result.axis = axis;
  auto t = Clock::now();
  const std::vector<Vec6>& e_avg = shared.e_avg;
  const DisturbanceSpectrum& dist = shared.dist;
  result.timings.spectra_s = shared.seconds;

  double omega = 0.0;
  if (omega_given) {
    omega = *omega_given;
    result.peak.given = true;
    result.peak.f_hz = omega / (2.0 * M_PI);
  } else {
    const PeakEstimate peak = find_peak(in.plant.freq_hz, e_avg, axis, options.peak_band_hz);
    omega = peak.omega_rad_s;
    result.peak.f_hz = peak.f_hz;
    // A coarse FRF grid can step over the error spectrum's largest line: say so (the design itself, like
    // the paper's, works on the FRF points; eq. 19 is then not checked where that line is).
    result.peak.between_points = check_between_points(in.errors, in.plant.freq_hz, e_avg, axis, options.peak_band_hz);
    const std::size_t k = peak.index;
    const double f_lo = in.plant.freq_hz[k > 0 ? k - 1 : k], f_hi = in.plant.freq_hz[k + 1 < n ? k + 1 : k];
    if (result.peak.between_points.amplitude > kBetweenPointsFactor * peak.amplitude &&
        !(result.peak.between_points.f_hz > f_lo && result.peak.between_points.f_hz < f_hi))
      result.warnings.push_back(
          "the FRF grid is too coarse for the error spectrum: between FRF points the averaged |e| reaches " +
          g6(result.peak.between_points.amplitude) + " at " + g6(result.peak.between_points.f_hz) +
          " Hz, above the largest value on the FRF points (" + g6(peak.amplitude) + " at " + g6(peak.f_hz) +
          " Hz, where the filter is placed); measure the FRF more finely there or give --omega");
  }
  // FFT-bin cross-check, limited to the FRF grid (where the exact search looks).
  std::array<double, 2> band = {in.plant.freq_hz.front(), in.plant.freq_hz.back()};
  if (options.peak_band_hz) band = {std::max(band[0], (*options.peak_band_hz)[0]), std::min(band[1], (*options.peak_band_hz)[1])};
  result.peak.bin_peaks_hz = region_bin_peaks_hz(in.errors, axis, band);
  t = Clock::now();
  const DesignGrid grid = make_design_grid(in.plant, in.controller, dist, axis, omega, options);
  result.timings.grid_s = seconds_since(t);

  optimize_alpha(grid, options, result, hooks);
  result.constraints.margins_plain = loop_margins(grid, 1.0, 1.0);
  if (options.cascade.enabled() && result.feasible()) extend_to_cascade(grid, options, result);

  if (hooks.predict_rms) {
    t = Clock::now();
    result.rms_without = pooled_rms(in.errors);
    if (result.feasible()) {
      Eq29Predictor predictor(in.plant, in.controller);
      if (result.cascade) {
        Eq29Predictor::CascadeBank bank;
        bank[static_cast<std::size_t>(axis)] = result.cascade->sections;
        result.rms_with = pooled_rms(predictor.predict_cascades(in.errors, bank));
      } else {
        result.rms_with = pooled_rms(predictor.predict(in.errors, axis, result.filter));
      }
    }
    result.timings.prediction_s = seconds_since(t);
  }
  require_worth_applying(options, result);
  result.timings.total_s = seconds_since(t0) + shared.seconds;
  result.timings.axis_cpu_s = thread_cpu_s() - cpu0;
  return result;
}
}  // namespace

DesignResult design_peak_filter(const DesignInput& in, const Options& options, const DesignHooks& hooks) {
  check_design_input(in, in.axis, options);
  return design_with_spectra(in, in.axis, in.omega_rad_s, options, hooks, shared_spectra(in));
}

Cascade result_sections(const DesignResult& r) {
  if (!r.feasible()) return {};
  if (r.cascade) return r.cascade->sections;
  return {FilterSection::peak(r.filter, r.filter.omega_rad_s)};
}

MultiAxisResult design_axes(const DesignInput& input, const std::vector<int>& axes, const Options& options,
                            const DesignHooks& hooks) {
  const auto t0 = Clock::now();
  if (axes.empty()) throw std::invalid_argument("design: no axis to design");
  for (std::size_t i = 0; i < axes.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      if (axes[i] == axes[j]) throw std::invalid_argument("design: axis " + axis_name(axes[i]) + " given twice");
  MultiAxisResult out;
  DesignHooks per_axis = hooks;
  per_axis.predict_rms = false;  // predicted once below with every axis' filters
  for (int axis : axes) check_design_input(input, axis, options);
  const SharedSpectra shared = shared_spectra(input);  // the same for every axis
  // A given omega belongs to one axis.
  const std::optional<double> omega = axes.size() > 1 ? std::nullopt : input.omega_rad_s;
  auto design_one = [&](int axis) { return design_with_spectra(input, axis, omega, options, per_axis, shared); };
  if (options.parallel_axes && axes.size() > 1 && !hooks.on_subproblem) {
    // Each axis' design reads only shared const data (input, options, the spectra) and writes only its
    // own result: independent of scheduling. The results are taken in the order asked, so the first
    // axis' exception is the one rethrown, as in the serial path (every thread is joined first).
    std::vector<std::future<DesignResult>> running;
    try {
      for (std::size_t i = 1; i < axes.size(); ++i) running.push_back(std::async(std::launch::async, design_one, axes[i]));
    } catch (const std::system_error&) {
      // No thread to be had: the serial path (the futures started are joined and dropped first).
      running.clear();
      Options serial = options;
      serial.parallel_axes = false;
      return design_axes(input, axes, serial, hooks);
    }
    std::exception_ptr first_error;
    try {
      out.axes.push_back(design_one(axes[0]));
    } catch (...) {
      first_error = std::current_exception();
    }
    for (auto& f : running) {
      try {
        DesignResult r = f.get();
        if (!first_error) out.axes.push_back(std::move(r));
      } catch (...) {
        if (!first_error) first_error = std::current_exception();
      }
    }
    if (first_error) std::rethrow_exception(first_error);
  } else {
    for (int axis : axes) out.axes.push_back(design_one(axis));
  }
  for (const DesignResult& r : out.axes) out.filters[static_cast<std::size_t>(r.axis)] = result_sections(r);
  out.mimo = check_mimo(input.plant, input.controller, out.filters);
  if (hooks.predict_rms) {
    Eq29Predictor predictor(input.plant, input.controller);
    out.rms_without = pooled_rms(input.errors);
    out.rms_with = pooled_rms(predictor.predict_cascades(input.errors, out.filters));
    for (DesignResult& r : out.axes) {  // each axis' own prediction (its filter alone), as a single design
      r.rms_without = out.rms_without;
      if (!r.feasible()) continue;
      Eq29Predictor::CascadeBank own;
      own[static_cast<std::size_t>(r.axis)] = result_sections(r);
      r.rms_with = pooled_rms(predictor.predict_cascades(input.errors, own));
    }
  }
  out.total_s = seconds_since(t0);
  return out;
}

void require_worth_applying(const Options& options, DesignResult& result) {
  if (!result.feasible()) return;
  auto finite = [](const std::optional<Vec6>& v) { return !v || v->allFinite(); };
  std::string why;
  if (!std::isfinite(result.filter.omega_rad_s) || !std::isfinite(result.filter.rho) ||
      !std::isfinite(result.filter.eta) || !std::isfinite(result.alpha.value))
    why = "the result has a non-finite filter parameter or alpha";
  else if (!finite(result.rms_without) || !finite(result.rms_with))
    why = "the eq. 29 prediction is not finite";
  else if (!(result.alpha.value > result.alpha.plain * options.alpha_stop_ratio))
    why = "the filter supports alpha = " + g12(result.alpha.value) + ", not more than the loop without filter (" +
          g12(result.alpha.plain) + ") by the bisection's resolution alpha_stop_ratio = " +
          g6(options.alpha_stop_ratio);
  if (why.empty()) return;
  result.status = DesignStatus::Infeasible;
  result.reason = why + ": nothing worth applying (feasible = false)";
  result.rms_with.reset();
}

namespace {
// The full report's lines on the second start (plane scan, narrow scan).
std::string second_start_report(const SecondStartSummary& ss, double alpha_plain) {
  std::ostringstream s;
  s.precision(6);
  const SeedScan& plane = ss.plane;
  const char* not_better = "not better, the point itself is the design";
  s << "plane scan        ";
  if (!plane.scanned) s << "not run";
  else {
    s << plane.points << " points in " << plane.time_s * 1e3 << " ms, " << plane.feasible_points << " feasible beyond alpha "
      << ss.alpha_from_start;
    if (plane.found)
      s << "; best (rho, eta) = (" << plane.rho << ", " << plane.eta << ") supports alpha " << plane.alpha_limit
        << "; second bisection "
        << (ss.bisection_used() ? "used" : ss.point_used() && !ss.from_narrow() ? not_better : "not better");
  }
  s << " (alpha from (rho_ini, eta_ini): " << ss.alpha_from_start << ")\n";
  if (ss.narrow.scanned) {
    const SeedScan& narrow = ss.narrow;
    s << "narrow scan       " << narrow.points << " filters (" << narrow_range() << ") in " << narrow.time_s * 1e3
      << " ms, " << narrow.feasible_points << " meeting eqs. 20-22";
    if (narrow.found)
      s << "; best (rho, eta) = (" << narrow.rho << ", " << narrow.eta << ") supports alpha "
        << narrow.alpha_limit << " (without filter " << alpha_plain << ")";
    s << "; second bisection from it "
      << (ss.from_narrow() ? (ss.bisection_used() ? "used" : ss.point_used() ? not_better : "not better") : "not run")
      << "\n";
  }
  return s.str();
}
}  // namespace

namespace {
// The cascade's sections in one line, e.g. "peak 6.45 Hz (rho 0.34, eta 0.042) * lead/lag w_z 25.4 Hz,
// w_p 76.3 Hz; alpha 0.48 (single 0.065)".
std::string cascade_text(const CascadeSummary& c) {
  std::ostringstream s;
  s.precision(4);
  for (std::size_t i = 0; i < c.sections.size(); ++i) {
    const FilterSection& f = c.sections[i];
    s << (i ? " * " : "");
    if (f.kind == FilterSection::Kind::Peak)
      s << "peak " << f.omega_rad_s / (2.0 * M_PI) << " Hz (rho " << f.rho << ", eta " << f.eta << ")";
    else
      s << "lead/lag w_z " << f.w_z_rad_s / (2.0 * M_PI) << " Hz, w_p " << f.w_p_rad_s / (2.0 * M_PI) << " Hz";
  }
  s.precision(6);
  s << "; alpha " << c.alpha << " (single filter " << c.alpha_single << ")";
  return s.str();
}
}  // namespace

std::string DesignResult::brief_report() const {
  std::ostringstream s;
  s.precision(6);
  s << to_string(status) << ": axis " << axis_name(axis) << ", omega " << filter.omega_rad_s << " rad/s (" << peak.f_hz
    << " Hz), ";
  if (feasible())
    s << "rho " << filter.rho << ", eta " << filter.eta << ", alpha " << alpha.value
      << (alpha.ng > 0.0 && !cascade ? " (bisection: no filter found at " + g6(alpha.ng) + ")" : std::string());
  else
    s << reason;
  if (cascade) s << "; cascade: " << cascade_text(*cascade);
  s << "; " << iterations.alpha_steps << " alpha steps, " << iterations.socp_total << " SOCPs, " << timings.total_s * 1e3
    << " ms";
  return s.str();
}

std::string DesignResult::full_report() const {
  std::ostringstream s;
  s.precision(6);
  s << "status            " << to_string(status) << (reason.empty() ? "" : " - " + reason) << "\n";
  s << "axis              " << axis_name(axis) << "\n";
  s << "omega             " << filter.omega_rad_s << " rad/s = " << peak.f_hz << " Hz" << (peak.given ? " (given)" : " (peak of averaged error spectrum)") << "\n";
  s << "FFT-bin peaks     ";
  for (double f : peak.bin_peaks_hz) s << f << " Hz  ";
  s << "(per region, bin spacing 1/(N T))\n";
  s << "rho, eta          " << filter.rho << ", " << filter.eta << "  (peak gain rho/eta = "
    << (filter.eta > 0 ? filter.rho / filter.eta : INFINITY) << ")\n";
  s << "alpha             " << alpha.value << " 1/unit (eq. 19 bound of the filter); bisection accepted " << alpha.bisection
    << ", its CCP found no filter at " << alpha.ng << " (0: none tried); bracket [" << alpha.lo << ", " << alpha.hi << "]\n";
  s << "alpha plain/init  " << alpha.plain << " (no filter), " << alpha.initial << " (initial filter)\n";
  s << "initial point     " << (initial_point.feasible ? "feasible" : "NOT feasible") << " - " << initial_point.report << "\n";
  s << "gershgorin band   ";
  if (gershgorin.f_c_hz) s << gershgorin.lo_hz << " .. " << gershgorin.hi_hz << " Hz (f_c = " << *gershgorin.f_c_hz << " Hz)\n";
  else s << "not applied (no gain crossover)\n";
  s << "iterations        " << iterations.alpha_steps << " alpha steps, " << iterations.socp_total << " SOCPs, "
    << iterations.solver_failures << " solver failures\n";
  for (const auto& st : iterations.steps)
    s << "  " << st.phase << " alpha " << st.alpha << ": " << to_string(st.outcome) << ", rho " << st.rho << ", eta " << st.eta
      << ", " << st.ccp_iterations << " CCP it" << (st.ccp_converged || st.outcome != CcpOutcome::Feasible ? "" : " (not converged)") << (st.note.empty() ? "" : " - " + st.note) << "\n";
  s << second_start_report(second_start, alpha.plain);
  if (cascade) {
    s << "cascade           " << cascade_text(*cascade) << "\n";
    for (const CascadeStage& st : cascade->stages)
      s << "  " << st.what << ": alpha " << st.alpha << " (" << st.sections << " sections)\n";
    s << "  " << cascade->sweeps << " sweeps, " << cascade->socps << " SOCPs, " << cascade->accepted
      << " accepted iterates (each checked directly on eqs. 19-22), " << cascade->seed_points << " scanned starts ("
      << cascade->seeds_used << " used), " << cascade->time_s * 1e3 << " ms\n";
  }
  s << "check (eqs 19-22) " << constraints.check.violation_summary() << "; worst g: eq19 " << constraints.check.ws_19.worst << " @ " << constraints.check.ws_19.worst_f_hz
    << " Hz, eq20 " << constraints.check.circle_20.worst << " @ " << constraints.check.circle_20.worst_f_hz << " Hz, eq21 " << constraints.check.gershgorin_21.worst << " @ "
    << constraints.check.gershgorin_21.worst_f_hz << " Hz, eq22 " << constraints.check.params_22 << "\n";
  s << "active            ";
  for (const auto& a : constraints.active) s << a.family << (a.f_hz > 0 ? " @ " + g6(a.f_hz) + " Hz" : "") << " (" << a.value << ")  ";
  s << "\n";
  auto margins_line = [&](const Margins& m) {
    std::ostringstream o;
    o.precision(5);
    o << "GM " << (m.gain_margin_db ? g6(*m.gain_margin_db) + " dB" : "n/a") << ", PM "
      << (m.phase_margin_deg ? g6(*m.phase_margin_deg) + " deg" : "n/a") << ", min circle distance " << m.min_circle_distance
      << " @ " << m.min_circle_distance_f_hz << " Hz, min |1+L| " << m.modulus_margin;
    return o.str();
  };
  s << "margins (filter)  " << margins_line(constraints.margins) << "\n";
  s << "margins (plain)   " << margins_line(constraints.margins_plain) << "\n";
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
