// Eq. 29 (designer/core/prediction.h Eq29Predictor::predict) against the twin: the prediction made from a
// scan WITHOUT the filter, compared with the same scan (same disturbance realization) simulated WITH it.
//
// What this test freezes: in steady state the prediction is exact. Over the second
// half of every region it matches the twin to <= 0.03 %; the whole-region prediction is 4-21 %
// pessimistic, and all of that comes from the start of each region. Eq. 29 is applied per region on
// the FFT bins, i.e. to the region's periodic extension: the prediction's first seconds carry the
// transient of the wrap from the region's end to its start, whereas on the stage (and in the twin) the
// filter runs on through the turn-around before the region, which the record does not contain.
#include <gtest/gtest.h>

#include <cmath>

#include "designer/core/prediction.h"
#include "twin/closed_loop.h"
#include "twin/controller.h"
#include "twin/scenario.h"

using namespace scantwin;
using namespace scantwin::designer;

namespace {

double rms_x(const RegionRecord& r, double from_fraction) {
  const Eigen::Index n = r.error.cols(), first = static_cast<Eigen::Index>(from_fraction * static_cast<double>(n));
  double acc = 0.0;
  for (Eigen::Index i = first; i < n; ++i) acc += r.error(0, i) * r.error(0, i);
  return std::sqrt(acc / static_cast<double>(n - first));
}

struct Probe {
  ScanRecord without, with, predicted;
};

Probe run(const PeakFilter& filter) {
  const twin::Scenario sc = twin::default_scenario();
  std::vector<double> f;
  for (int k = 0; k < 1000; ++k) f.push_back(std::pow(10.0, std::log10(500.0) * k / 999.0));  // 1..500 Hz
  const PlantFrf plant = twin::analytic_discrete_frf(sc, f);
  ControllerFrf controller;
  controller.freq_hz = f;
  const twin::DiagonalController c(sc.controller);
  for (double fk : f) controller.C.push_back(c.discrete_frf(fk));
  twin::ScanSimOptions o;
  o.record_control = false;
  Probe p;
  p.without = twin::simulate_scan(sc, o).errors;
  o.peak_filters.push_back(twin::PeakFilterSetting{0, 0, filter});
  p.with = twin::simulate_scan(sc, o).errors;
  Eq29Predictor predictor(plant, controller);
  p.predicted = predictor.predict(p.without, 0, filter);
  return p;
}

}  // namespace

class PredictionVsTwin : public ::testing::TestWithParam<PeakFilter> {};

TEST_P(PredictionVsTwin, IsExactInSteadyStateAndWithinTenPercentOverWholeRegions) {
  const Probe p = run(GetParam());
  ASSERT_EQ(p.with.regions.size(), p.predicted.regions.size());
  for (std::size_t r = 0; r < p.with.regions.size(); ++r) {
    const double before = rms_x(p.without.regions[r], 0.0);
    const double meas_all = rms_x(p.with.regions[r], 0.0), pred_all = rms_x(p.predicted.regions[r], 0.0);
    const double meas_late = rms_x(p.with.regions[r], 0.5), pred_late = rms_x(p.predicted.regions[r], 0.5);
    std::printf("region %zu: x without %.3f, with: measured %.3f predicted %.3f (whole), %.3f vs %.3f (2nd half)\n",
                r + 1, before, meas_all, pred_all, meas_late, pred_late);
    EXPECT_LT(meas_all, 0.5 * before);                          // the filter works (cogging line)
    EXPECT_NEAR(pred_late, meas_late, 0.002 * meas_late) << "region " << r + 1;  // steady state: exact
    EXPECT_LT(std::abs(pred_all / meas_all - 1.0), 0.10) << "region " << r + 1;  // whole region
  }
}

// The default scenario's design (rho = 1 face) and a narrower filter like the public case's (rho < 1).
INSTANTIATE_TEST_SUITE_P(Filters, PredictionVsTwin,
                         ::testing::Values(PeakFilter{41.0896, 1.0, 0.0061646},
                                           PeakFilter{41.0896, 0.6, 0.05}));
