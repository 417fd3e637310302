// The general eq. 29 (designer/prediction.h Eq29Predictor::transform) against the twin itself:
// a scan simulated WITH a running peak filter, mapped back to "without" by the designer, compared
// with the same scan (same disturbance realization) simulated without the filter. This is what
// `designer serve` relies on to redesign while a filter runs (designer/node_designer.h).
#include <gtest/gtest.h>

#include "designer/core/peak.h"
#include "designer/core/prediction.h"
#include "designer/core/spectra.h"
#include "twin/closed_loop.h"
#include "twin/controller.h"
#include "twin/identification.h"
#include "twin/scenario.h"

using namespace scantwin;
using namespace scantwin::designer;

namespace {

struct Case {
  twin::Scenario scenario;
  PlantFrf plant;
  ControllerFrf controller;
};

Case make_case(double velocity_m_s, bool identified = false) {
  Case c;
  c.scenario = twin::default_scenario();
  c.scenario.scan.velocity_m_s = velocity_m_s;
  std::vector<double> f;
  for (int k = 0; k < 1000; ++k) f.push_back(std::pow(10.0, std::log10(500.0) * k / 999.0));  // 1..500 Hz
  c.plant = identified ? twin::identify_plant(c.scenario).measured : twin::analytic_discrete_frf(c.scenario, f);
  f = c.plant.freq_hz;
  twin::DiagonalController ctrl(c.scenario.controller);
  c.controller.freq_hz = f;
  for (double fk : f) c.controller.C.push_back(ctrl.discrete_frf(fk));
  return c;
}

ScanRecord scan(const twin::Scenario& s, const std::vector<PeakFilter>& x_filters) {
  twin::ScanSimOptions o;
  o.record_control = false;
  for (std::size_t i = 0; i < x_filters.size(); ++i) o.peak_filters.push_back(twin::PeakFilterSetting{0, i, x_filters[i]});
  return twin::simulate_scan(s, o).errors;
}

double x_amplitude_at(const ScanRecord& r, double f_hz) {
  return average_amplitude(region_spectra_at(r, {f_hz}))[0](0);
}

}  // namespace

// Filter set 1 of the velocity_change scenario (designed at 0.1 m/s for the 6.54 Hz cogging line),
// running while the stage scans at 0.13 m/s (line at 8.50 Hz, where the broad rho = 1 filter still
// suppresses it by ~12 dB).
class FilterRemoval : public ::testing::TestWithParam<bool> {};

TEST_P(FilterRemoval, RecoversTheUnfilteredLineOutsideTheRunningFiltersCore) {
  const Case c = make_case(0.13, GetParam());
  const PeakFilter f1{41.09, 1.0, 0.0030537};
  const ScanRecord without = scan(c.scenario, {});
  const ScanRecord with = scan(c.scenario, {f1});
  Eq29Predictor map(c.plant, c.controller);
  Eq29Predictor::FilterBank running;
  running[0] = {f1};
  const ScanRecord back = map.transform(with, running, {}, 10.0);

  const double line_hz = 0.13 / c.scenario.disturbances.cogging.pitch_m;  // 8.502 Hz
  const double a_true = x_amplitude_at(without, line_hz), a_with = x_amplitude_at(with, line_hz),
               a_back = x_amplitude_at(back, line_hz);
  std::printf("x line %.3f Hz: without %.3f, with filter 1 %.3f, mapped back %.3f count\n", line_hz, a_true, a_with,
              a_back);
  EXPECT_LT(a_with, 0.5 * a_true);                // the broad filter does suppress it (~12 dB)
  EXPECT_NEAR(a_back, a_true, 0.10 * a_true);     // and the map undoes that
  // The designer's peak search on the mapped-back record finds the moved line, as on the truth.
  const auto peak_of = [&](const ScanRecord& r) {
    return find_peak(c.plant.freq_hz, average_amplitude(region_spectra_at(r, c.plant.freq_hz)), 0).f_hz;
  };
  const double f_true = peak_of(without), f_back = peak_of(back);
  std::printf("x peak: without %.3f Hz, mapped back %.3f Hz\n", f_true, f_back);
  EXPECT_NEAR(f_true, line_hz, 0.02 * line_hz);
  EXPECT_NEAR(f_back, f_true, 0.02 * f_true);
  // RMS: within 10 % of the truth.
  const double rms_true = pooled_rms(without)(0), rms_back = pooled_rms(back)(0);
  std::printf("x RMS: without %.3f, with %.3f, mapped back %.3f count\n", rms_true, pooled_rms(with)(0), rms_back);
  EXPECT_NEAR(rms_back, rms_true, 0.10 * rms_true);
}

// false: the exact FRF of the twin; true: the FRF identified by the twin's closed-loop experiment
// (what stage_sim publishes and the designer uses).
INSTANTIATE_TEST_SUITE_P(ExactAndIdentifiedFrf, FilterRemoval, ::testing::Values(false, true));
