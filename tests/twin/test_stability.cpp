// The twin's model-based stability verdict (twin/stability.h) against the twin's own loop run in
// time (structured plant, controller, peak filter bank: another code path than the dense matrix):
// from an impulse, the response grows where the spectral radius is > 1 and decays where it is < 1.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "twin/closed_loop.h"
#include "twin/controller.h"
#include "twin/lti.h"
#include "twin/plant.h"
#include "twin/scenario.h"
#include "twin/stability.h"

using namespace scantwin;
using namespace scantwin::twin;

namespace {
// RMS of the output over the third and the fourth quarter of n samples after an impulse on every
// input (no sensor model, no disturbance: the linear loop alone).
std::pair<double, double> impulse_growth(const Scenario& s, const std::vector<PeakFilterSetting>& filters, long n) {
  StructuredPlant plant(StagePlant(s.plant), s.control_period_s());
  DiagonalController ctrl(s.controller);
  PeakFilterBank bank(s.control_period_s());
  for (const auto& f : filters) {
    bank.set(f.axis, f.slot, f.params);
  }
  double e3 = 0.0, e4 = 0.0;
  Vec6 kick = Vec6::Constant(100.0);  // N, N m for one sample
  for (long k = 0; k < n; ++k) {
    const Vec6 y = plant.output();
    const Vec6 u = ctrl.step(bank.step(-y));
    plant.step(u + (k == 0 ? kick : Vec6::Zero()));
    if (k >= n / 2) (k < 3 * n / 4 ? e3 : e4) += y.squaredNorm();
  }
  return {std::sqrt(e3), std::sqrt(e4)};
}

std::array<FilterChain, kNumAxes> chains_of(const std::vector<PeakFilterSetting>& f, double Ts) {
  std::array<FilterChain, kNumAxes> c;
  for (const auto& x : f) c[x.axis].push_back(peak_filter_section_model(x.params, Ts));
  return c;
}
}  // namespace

TEST(ModelStability, SpectralRadiusAgreesWithTheLoopRunInTime) {
  const Scenario s = default_scenario();
  const double Ts = s.control_period_s();
  auto hz = [](double f) { return 2 * M_PI * f; };
  const std::vector<std::vector<PeakFilterSetting>> cases = {
      {},                                                            // the running loop
      {{0, 0, {hz(80.0), 0.3, 0.02}}},                               // unstable (two crossovers)
      {{0, 0, {hz(10.0), 0.3, 0.02}}},                               // stable
      {{0, 0, {hz(15.0), 1.0, 0.1}}},                                // unstable (phase margin gone)
      {{3, 0, {hz(120.0), 0.05, 0.001}}},                            // stable, narrow
      {{0, 0, {hz(200.0), 0.01, 0.0001}}},                           // unstable, narrow
      {{0, 0, {hz(6.5), 0.3, 0.01}}, {0, 1, {hz(41.0), 0.2, 0.05}}, {4, 0, {hz(30.0), 0.1, 0.02}}},  // unstable
  };
  int unstable = 0;
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const ModelStability m = closed_loop_stability(s, chains_of(cases[i], Ts));
    // The same loop through the peak-filter route of dense_closed_loop (its own section assembly).
    const double ref = spectral_radius(dense_closed_loop(s, cases[i]).A);
    EXPECT_NEAR(m.spectral_radius, ref, 1e-11) << "case " << i;
    ASSERT_GT(std::abs(m.spectral_radius - 1.0), 5e-5) << "case " << i << ": the time run must be decisive";
    const auto [r3, r4] = impulse_growth(s, cases[i], 80000);
    const bool grows = r4 > r3;
    EXPECT_EQ(grows, m.spectral_radius > 1.0) << "case " << i << ": radius " << m.spectral_radius << ", RMS " << r3
                                              << " -> " << r4;
    EXPECT_EQ(m.slowest_decay_per_s < 0.0, m.spectral_radius > 1.0);
    unstable += m.spectral_radius > 1.0 ? 1 : 0;
    std::printf("case %zu: spectral radius %.10f, impulse RMS %.3g -> %.3g\n", i, m.spectral_radius, r3, r4);
  }
  EXPECT_EQ(unstable, 4);
}
