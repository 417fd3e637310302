// Settings of one peak-filter design (paper section 4.2 defaults); loaded from design.yaml by designer/io/design_yaml.h.
#pragma once

#include <array>
#include <cstddef>
#include <optional>
#include <vector>
#include <string>

#include "designer/socp/settings.h"
#include "twin/margins.h"

namespace scantwin::designer {

// Upper and lower bounds of Options::validate() beyond the paper's own conditions (the values a
// design.yaml may give; data-formats.md "Design settings").
// g_m = 10^(gm_db / 20): 40 dB (g_m = 100) already asks |L| <= 0.01 at the phase crossover, beyond any
// servo's requirement; far above it g_m overflows (gm_db 6000 -> inf) and the circle of eqs. 14-15
// degenerates to a point, which the CCP cannot linearize.
inline constexpr double kMaxGmDb = 40.0;
// The CCP stop compares relative changes of rho and eta, which the SOCP solver resolves to ~1e-8 and
// double rounding to ~1e-16: a ccp_tol below ~50 eps can never be met, only run into the iteration cap.
inline constexpr double kMinCcpTol = 1e-14;
// The CCP converges in tens of iterations (default cap 100); one iteration is one SOCP solve (~2 ms
// on the public case), and a design runs up to ~40 CCPs (bisection, bracket, global seed), so 1000
// bounds a design at minutes instead of hanging (1e9 iterations ran for days).
inline constexpr int kMaxCcpIterations = 1000;
// Bisection steps and bracket doublings: 2^200 ~ 1e60 spans any alpha bracket.
inline constexpr int kMaxBisectionSteps = 1000;
inline constexpr int kMaxBracketDoublings = 200;

// Beyond the paper (issue 20): a cascade of peak filters per axis with tuned frequencies and an optional
// lead/lag compensator, designed jointly on eqs. 19-22 of the whole cascade (designer/core/cascade.h).
// The defaults (one filter, omega fixed, no compensator) are the paper's design, unchanged.
inline constexpr int kMaxCascadeFilters = 4;
struct CascadeOptions {
  // K: peak filters per axis, 1..kMaxCascadeFilters; 0 = "auto": add filters (up to kMaxCascadeFilters)
  // while each raises alpha by more than the bisection's resolution (alpha_stop_ratio).
  int filters = 1;
  bool tune_omega = false;    // each peak's omega tuned within +- omega_band of its line
  double omega_band = 0.05;   // relative half width of the tuning band, in (0, 0.5)
  bool compensator = false;   // add one lead/lag section (1 + s/w_z) / (1 + s/w_p)
  // The compensator's w_z and w_p lie in [band[0], band[1]] x 2 pi f_c (f_c: eq. 21's crossover), and
  // 1 / max_ratio <= w_p / w_z <= max_ratio (its high-frequency gain change is w_p / w_z: beyond the
  // FRF grid nothing is checked, so it stays modest by default).
  std::array<double, 2> compensator_band = {0.2, 5.0};
  double compensator_max_ratio = 3.0;
  int max_sweeps = 12;        // block-coordinate sweeps over the sections
  // A joint step that raises alpha by less than this (relative) ends the sweep's joint steps, as a
  // block step that does ends that section's steps; 0: every joint step that raises alpha at all
  // (> 1e-12) continues them (before 2026-12-22).
  double joint_min_gain = 1e-4;
  bool enabled() const { return filters != 1 || tune_omega || compensator; }
};

struct Options {
  // Circle condition (paper eqs. 14-15): g_m in (0, kMaxGmDb] dB, 0 < Phi_m < 90 deg.
  twin::MarginSpec margins;
  // Parameter constraints (eq. 22): 0 <= beta eta <= rho <= 1.
  double beta = 2.0;     // minimum peak gain rho/eta (> 1)
  // CCP start (eqs. 26-28 are linearized at the previous iterate; the first at these).
  double rho_ini = 1e-2;
  double eta_ini = 1e-3;
  // Bisection bracket on alpha (1 / disturbance unit); found automatically when absent.
  std::optional<double> alpha_min;
  std::optional<double> alpha_max;
  double alpha_stop_ratio = 1.01;  // stop when alpha_ng / alpha_ok <= this (> 1)
  int max_bisection_steps = 200;   // safety cap (the ratio test ends long before)
  int max_bracket_doublings = 60;  // automatic upper end: doubling steps before giving up
  // MIMO condition (eq. 21) applies for band[0] f_c <= f < band[1] f_c, f_c = first gain crossover
  // of |P_ll C_l| (loop without filter); lambda = 0 elsewhere.
  std::array<double, 2> gershgorin_band = {0.5, 2.0};
  // Peak search band for omega (Hz); absent = the whole FRF grid.
  std::optional<std::array<double, 2>> peak_band_hz;
  // CCP: stop when |rho_i - rho_{i-1}| <= ccp_tol * max(rho_i, 1e-12) and the same for eta.
  double ccp_tol = 1e-6;
  int ccp_max_iterations = 100;
  // Also require eta to stop moving. Off by default: where rho sits on a bound (e.g. rho = 1) the
  // objective does not determine eta and the interior-point solution drifts along the flat direction.
  bool ccp_require_eta_still = false;
  // Each linearized constraint is tightened by this relative margin: (1 + m) ||.|| <= Re(...), so the
  // solution satisfies eqs. 19-21 strictly despite the solver's finite accuracy.
  double constraint_margin = 1e-7;
  // Constraint generation in each CCP subproblem (exact; designer/ccp.h): solve on a working set of
  // the least-slack cones, add every omitted cone that the solution violates or nearly touches, and
  // solve again until none does. false: always the full subproblem (e.g. to compare).
  bool ccp_constraint_generation = true;
  // After the bisection from (rho_ini, eta_ini), scan the filter plane (eqs. 19-22 evaluated directly on
  // a 20 x 20 grid of (rho, rho / eta)) and, where a point supports a larger alpha, bisect again from it
  // (design.h, scan_filter_plane); the larger result is kept. false: the paper's single bisection only.
  bool global_seed = true;
  // A constraint family counts as active where its normalized slack is within this of zero.
  double active_tol = 1e-3;
  socp::Settings solver;
  CascadeOptions cascade;
  // design_axes: the axes' own designs (independent until the MIMO check) in parallel threads, one per
  // axis (std::async); the result is bit for bit the serial one (tests/designer/core/test_cascade.cpp).
  // false: one after the other in the calling thread (also whenever DesignHooks::on_subproblem is set,
  // so that the caller's hook is never called concurrently).
  bool parallel_axes = true;
  // Settings of the running designer only (`designer serve`, designer/node/node_designer.h; design.yaml
  // keys axes, cascade_gone_fraction, cascade_redesign_margin): unset = its own defaults / flags.
  struct Running {
    std::vector<int> axes;                          // axes it designs (axis indices, x = 0), in order
    std::optional<double> cascade_gone_fraction;    // (0, 1)
    std::optional<double> cascade_redesign_margin;  // [0, 1)
  };
  Running running;

  // Throws std::invalid_argument naming the first bad field.
  void validate() const;
};

}  // namespace scantwin::designer
