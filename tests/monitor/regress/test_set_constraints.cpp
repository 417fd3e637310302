// What `margins_held` and `binding` are evaluated on (monitor/regress/regress.h set_constraint_worst):
// eqs. 20 and 21 of a filter set's WHOLE cascades as the twin realizes them (Tustin sections,
// stage_sim's axis_filter_chain), against the designer's direct check of the continuous cascade
// (designer/core/cascade.h check_cascade, another code path), on the public paper-like case with a
// jointly designed two-peak + lead/lag cascade; and the same set without its lead/lag, which the
// old evaluation (first peak only) saw, differs.
#include <gtest/gtest.h>

#include <cmath>

#include "designer/core/cascade.h"
#include "designer/core/design.h"
#include "designer/io/design_yaml.h"
#include "monitor/regress/regress.h"
#include "twin/io/data_files.h"

namespace sd = scantwin::designer;
namespace io = scantwin::io;
using namespace scantwin;

namespace {

const std::string kCase = std::string(SCANTWIN_TEST_DATA) + "/public_paperlike/";
constexpr double kTs = 1e-4;  // the twin's servo period (10 kHz)

net::FilterSetMsg set_of(int axis, const sd::Cascade& c, bool with_lead) {
  net::FilterSetMsg s;
  s.design_id = 1;
  for (const sd::FilterSection& sec : c) {
    if (sec.kind == sd::FilterSection::Kind::Peak) s.axes[axis].filters.push_back(sec.as_peak());
    else if (with_lead) s.axes[axis].compensator = LeadLag::of(sec.w_z_rad_s, sec.w_p_rad_s);
  }
  return s;
}

}  // namespace

TEST(SetConstraints, TheWholeRealizedCascadeAgreesWithTheDesignersContinuousCheck) {
  sd::DesignInput in;
  sd::Options opt = sd::load_design_yaml(kCase + "design.yaml");
  in.plant = io::read_plant_csv(kCase + "plant.csv");
  in.controller = io::read_controller_csv(kCase + "controller.csv", {&in.plant.freq_hz});
  in.errors = io::read_errors_csv(kCase + "errors.csv");
  in.disturbance = io::read_disturbance_csv(kCase + "disturbance.csv", {&in.plant.freq_hz});
  in.axis = 0;
  opt.cascade.filters = 2;
  opt.cascade.tune_omega = true;
  opt.cascade.compensator = true;
  const sd::MultiAxisResult m = sd::design_axes(in, {0}, opt);
  ASSERT_TRUE(m.axes.front().feasible()) << m.axes.front().reason;
  const sd::Cascade& c = m.filters[0];
  bool has_lead = false;
  for (const auto& s : c) has_lead = has_lead || s.kind == sd::FilterSection::Kind::Lead;
  ASSERT_TRUE(has_lead) << "the case's cascade has a lead/lag (docs: alpha 0.38-0.43 need one)";

  // The designer's direct check of the continuous cascade (eqs. 20, 21 on the same grid).
  const sd::DesignGrid g = sd::make_design_grid(in.plant, in.controller, *in.disturbance, 0, c.front().omega_rad_s, opt);
  const sd::ConstraintCheck direct = sd::check_cascade(g, c, 0.0);
  const monitor::SetConstraintWorst w = monitor::set_constraint_worst(in.plant, in.controller, set_of(0, c, true), opt, kTs);
  ASSERT_TRUE(w.circle && w.gershgorin);
  // Tustin prewarped at each section's centre vs the continuous model: (w Ts)^2 ~ 1e-3 at 50 Hz.
  EXPECT_NEAR(*w.circle, direct.circle_20.worst, 2e-3) << "circle";
  EXPECT_NEAR(*w.gershgorin, direct.gershgorin_21.worst, 2e-3) << "gershgorin";
  EXPECT_LE(*w.circle, 1e-3);  // margins_held's bound: the designed cascade holds them
  EXPECT_LE(*w.gershgorin, 1e-3);

  // Without its lead/lag the loop is another one: the evaluation sees it.
  const monitor::SetConstraintWorst no_lead =
      monitor::set_constraint_worst(in.plant, in.controller, set_of(0, c, false), opt, kTs);
  sd::Cascade peaks;
  for (const auto& s : c)
    if (s.kind == sd::FilterSection::Kind::Peak) peaks.push_back(s);
  const sd::ConstraintCheck direct_peaks = sd::check_cascade(g, peaks, 0.0);
  EXPECT_NEAR(*no_lead.circle, direct_peaks.circle_20.worst, 2e-3);
  EXPECT_GT(std::abs(*no_lead.circle - *w.circle), 1e-2) << "the lead/lag changes eq. 20's worst value";
  std::printf("eq. 20 g_max: whole cascade %.4f (designer's continuous check %.4f), peaks only %.4f; eq. 21 g_max %.4f\n",
              *w.circle, direct.circle_20.worst, *no_lead.circle, *w.gershgorin);

  // A set without any section: nothing to evaluate.
  const monitor::SetConstraintWorst none = monitor::set_constraint_worst(in.plant, in.controller, net::FilterSetMsg{}, opt, kTs);
  EXPECT_FALSE(none.circle || none.gershgorin);
}
