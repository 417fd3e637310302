// The SIMD layouts of the closed-loop step (twin/closed_loop.cpp, twin/controller.cpp) on the
// shapes the default scenario does not exercise: an odd number of plant blocks (a zero padding
// block in the last pair) and controller cascades of different lengths per axis (identity padding
// sections), plus copies of a running plant. References: the plant's exact discrete state space
// (StagePlant::discrete) and the scalar SosFilter run on each axis' cascade.
#include <gtest/gtest.h>

#include <array>
#include <random>

#include "tests/twin/loop_reference.h"
#include "twin/closed_loop.h"
#include "twin/scenario.h"

using namespace scantwin;
using namespace scantwin::twin;

TEST(StructuredPlant, OddBlockCountAndCopiesMatchDiscreteStateSpace) {
  Scenario s = default_scenario();
  ASSERT_FALSE(s.plant.modes.empty());
  s.plant.modes.pop_back();  // 6 rigid + 5 modes = 11 blocks
  const StagePlant plant(s.plant);
  const DiscreteStateSpace d = plant.discrete(s.control_period_s());
  StructuredPlant sp(plant, s.control_period_s());
  ASSERT_EQ(sp.blocks(), 11);
  const test::MaxDeviation m = test::compare_with_discrete(sp, d, 5, 3000, [&](int k) {
    if (k == 1500) {  // a copy continues exactly where the original was
      StructuredPlant copy = sp;
      sp = copy;
    }
  });
  EXPECT_GT(m.max_ref, 1.0);
  EXPECT_LT(m.max_err, 1e-9 * m.max_ref);
  sp.reset();
  EXPECT_EQ(sp.output(), Vec6::Zero());
  EXPECT_EQ(sp.state(), Eigen::VectorXd::Zero(2 * sp.blocks()));  // continuous part only
}

TEST(DiagonalController, CascadesOfDifferentLengthsEqualScalarSosFilters) {
  ControllerParams c = default_scenario().controller;
  c.axis[2].lowpass_hz = 800.0;  // 5 sections
  c.axis[4].notch_hz = 0.0;      // 3 sections
  DiagonalController dc(c);
  ASSERT_EQ(dc.sos(2).sections.size(), dc.sos(0).sections.size() + 1);
  ASSERT_EQ(dc.sos(4).sections.size() + 1, dc.sos(0).sections.size());
  std::array<SosFilter, kNumAxes> ref;
  for (int l = 0; l < kNumAxes; ++l) ref[l] = SosFilter(dc.sos(l));
  std::mt19937_64 rng(7);
  std::normal_distribution<double> n(0.0, 3.0);
  double max_u = 0;
  for (int k = 0; k < 4000; ++k) {
    Vec6 e;
    for (int i = 0; i < 6; ++i) e[i] = n(rng);
    const Vec6 u = dc.step(e);
    for (int l = 0; l < kNumAxes; ++l) {
      const double r = ref[l].step(e[l]);
      ASSERT_EQ(u[l], r) << "axis " << l << " sample " << k;  // same operations in the same order
      max_u = std::max(max_u, std::abs(r));
    }
    if (k == 2000) {
      dc.reset();
      for (auto& f : ref) f.reset();
    }
  }
  EXPECT_GT(max_u, 0.0);
}
