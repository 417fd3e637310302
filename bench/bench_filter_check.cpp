// The twin's check of a received filter set (stage_sim/node/node_filter_check.h) and its parts, on
// the default scenario's analytic FRF (1000 points, 1-500 Hz): how long applying a set waits.
//   bench_filter_check [repetitions]
// Per set kind: the whole check_filter_set, the MIMO count (twin/nyquist.h), one SISO count, the
// model's spectral radius (twin/stability.h), and, as the reference the check had before, one pass
// of the filtered loop over the grid (what the circle condition costs). Wall-clock, median of the
// repetitions, single thread.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <vector>

#include "stage_sim/node/node_filter_check.h"
#include "twin/controller.h"
#include "twin/identification.h"
#include "twin/scenario.h"

using namespace scantwin;

namespace {
double median_ms(int reps, const std::function<void()>& f) {
  std::vector<double> t;
  for (int i = 0; i < reps; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    f();
    t.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  std::sort(t.begin(), t.end());
  return t[t.size() / 2];
}
volatile double sink = 0.0;
}  // namespace

int main(int argc, char** argv) {
  const int reps = argc > 1 ? std::max(1, std::atoi(argv[1])) : 21;
  const twin::Scenario s = twin::default_scenario();
  const double Ts = s.control_period_s();
  const auto grid = log_frequency_grid_hz(1.0, 500.0, 1000);
  const PlantFrf P = twin::analytic_discrete_frf(s, grid);
  const twin::DiagonalController ctrl(s.controller);
  ControllerFrf C{grid, {}};
  std::vector<Mat6c> L0;
  for (std::size_t k = 0; k < grid.size(); ++k) {
    C.C.push_back(ctrl.discrete_frf(grid[k]));
    L0.push_back(P.P[k] * C.C[k].asDiagonal());
  }
  struct Case {
    const char* name;
    std::vector<std::pair<int, PeakFilter>> filters;
  };
  const std::vector<Case> cases = {
      {"x 6.5 Hz rho 0.3 eta 0.01 (designer-like)", {{0, {2 * M_PI * 6.5, 0.3, 0.01}}}},
      {"x 80 Hz rho 0.3 eta 0.02 (unstable)", {{0, {2 * M_PI * 80.0, 0.3, 0.02}}}},
      {"x 200 Hz rho 0.01 eta 1e-4 (narrow)", {{0, {2 * M_PI * 200.0, 0.01, 1e-4}}}},
      {"x, z, ty: 2 filters each", {{0, {2 * M_PI * 6.5, 0.3, 0.01}}, {0, {2 * M_PI * 41.0, 0.05, 0.02}},
                                   {3, {2 * M_PI * 12.0, 0.2, 0.05}}, {3, {2 * M_PI * 120.0, 0.02, 0.01}},
                                   {5, {2 * M_PI * 9.0, 0.1, 0.05}}, {5, {2 * M_PI * 60.0, 0.05, 0.03}}}},
  };
  std::printf("repetitions %d (median), default scenario, analytic FRF %zu points\n", reps, grid.size());
  std::printf("%-44s %9s %9s %9s %9s %9s %7s\n", "set", "check ms", "MIMO ms", "SISO ms", "model ms", "grid ms",
              "points");
  for (const auto& cs : cases) {
    net::FilterSetMsg set;
    set.design_id = 1;
    for (const auto& [l, p] : cs.filters) set.axes[l].filters.push_back(p);
    std::array<twin::FilterChain, kNumAxes> chains;
    for (int l = 0; l < kNumAxes; ++l) chains[l] = stage_sim::axis_filter_chain(set.axes[l], Ts);
    const int l0 = cs.filters.front().first;
    std::vector<cdouble> Ll(grid.size());
    for (std::size_t k = 0; k < grid.size(); ++k) Ll[k] = L0[k](l0, l0);
    long points = 0;
    const double t_check = median_ms(reps, [&] { sink = sink + stage_sim::check_filter_set(set, P, C, Ts, {}, s).accepted; });
    const double t_mimo = median_ms(reps, [&] { points = twin::mimo_winding_change(grid, L0, chains, Ts).evaluations; });
    const double t_siso = median_ms(reps, [&] { sink = sink + twin::siso_winding_change(grid, Ll, chains[l0], Ts).turns; });
    const double t_model = median_ms(reps, [&] { sink = sink + twin::closed_loop_stability(s, chains).spectral_radius; });
    const double t_grid = median_ms(reps, [&] {
      double acc = 0.0;
      for (int l = 0; l < kNumAxes; ++l)
        if (!chains[l].empty())
          for (std::size_t k = 0; k < grid.size(); ++k)
            acc += std::abs(L0[k](l, l) * twin::filter_chain_frf(chains[l], 2 * M_PI * grid[k], Ts));
      sink = sink + acc;
    });
    std::printf("%-44s %9.2f %9.2f %9.2f %9.2f %9.3f %7ld\n", cs.name, t_check, t_mimo, t_siso, t_model, t_grid, points);
  }
  return 0;
}
