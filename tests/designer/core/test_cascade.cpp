// The cascade design (designer/core/cascade.h, issue 20) on the public paper-like case, checked against
// computations of its own: the cascade's eqs. 19-22 from the paper's formulas with this file's own
// section formulas (test_support.h's IndependentEvaluator), a random search around the design, the
// K = 1 path against the paper's design, and eq. 29 with a cascade against the single-filter path.
#include <gtest/gtest.h>

#include <complex>
#include <random>

#include <Eigen/SVD>

#include "designer/core/cascade.h"
#include "designer/core/design.h"
#include "designer/core/prediction.h"
#include "designer/io/design_yaml.h"
#include "test_support.h"
#include "twin/filter_chain.h"
#include "twin/nyquist.h"

using namespace scantwin;
using namespace scantwin::designer;
namespace ts = scantwin::testing_support;
using cd = std::complex<double>;

namespace {

DesignInput public_input() {
  const auto& c = ts::public_case();
  DesignInput in;
  in.plant = c.plant;
  in.controller = c.controller;
  in.errors = c.errors;
  in.disturbance = c.disturbance;
  in.axis = 0;
  return in;
}

Options public_options() { return load_design_yaml(ts::kCaseDir + "design.yaml"); }

// This file's own section formulas (not filter_section.h): (s^2 + b s + a) / (s^2 + c s + a) with
// a = omega^2, b = 2 rho omega, c = 2 eta omega; (1 + s / w_z) / (1 + s / w_p).
cd own_section(const FilterSection& f, double w) {
  const cd s(0.0, w);
  if (f.kind == FilterSection::Kind::Peak) {
    const double a = f.omega_rad_s * f.omega_rad_s, b = 2.0 * f.rho * f.omega_rad_s, c = 2.0 * f.eta * f.omega_rad_s;
    return (s * s + b * s + a) / (s * s + c * s + a);
  }
  return (1.0 + s / f.w_z_rad_s) / (1.0 + s / f.w_p_rad_s);
}
cd own_cascade(const Cascade& c, double w) {
  cd f = 1.0;
  for (const FilterSection& s : c) f *= own_section(s, w);
  return f;
}

// Eq. 20 on x between the FRF points in [f_lo, f_hi) Hz, `steps` points per interval, P and C
// interpolated as eq. 29 does: max of 1 - |L + sigma| / r_m (< 0 holds).
double worst_circle_between(const Cascade& c, double f_lo, double f_hi, int steps) {
  const auto& pc = ts::public_case();
  const twin::CircleCondition circle = twin::circle_condition(public_options().margins);
  double worst = -INFINITY;
  for (std::size_t k = 0; k + 1 < pc.plant.size(); ++k) {
    if (pc.plant.freq_hz[k] < f_lo || pc.plant.freq_hz[k] >= f_hi) continue;
    for (int i = 0; i < steps; ++i) {
      const double f = pc.plant.freq_hz[k] * std::pow(pc.plant.freq_hz[k + 1] / pc.plant.freq_hz[k], double(i) / steps);
      Mat6c P;
      Vec6c C;
      if (!interpolate_loop(pc.plant, pc.controller, f, P, C)) return INFINITY;
      const cd L = P(0, 0) * C(0) * own_cascade(c, 2.0 * M_PI * f);
      worst = std::max(worst, 1.0 - std::abs(L + circle.sigma) / circle.radius);
    }
  }
  return worst;
}

ts::IndependentEvaluator evaluator(const Options& o) {
  const auto& c = ts::public_case();
  return ts::IndependentEvaluator(c.plant, c.controller, c.disturbance, 0, 1.0, o.margins.gm_db, o.margins.pm_deg, o.beta,
                                  o.gershgorin_band[0], o.gershgorin_band[1]);
}

double own_params_22(const Cascade& c, double beta) {
  double v = -INFINITY;
  for (const FilterSection& s : c)
    if (s.kind == FilterSection::Kind::Peak) v = std::max({v, beta * s.eta - s.rho, -s.eta, s.rho - 1.0});
  return v;
}

struct Designs {
  DesignResult a, b, c, d;
};

// (a) the paper's single filter, (b) omega tuned, (c) two peaks jointly, (d) two peaks + lead/lag.
const Designs& designs() {
  static const Designs ds = [] {
    Designs r;
    const DesignInput in = public_input();
    Options o = public_options();
    r.a = design_peak_filter(in, o);
    o.cascade.tune_omega = true;
    r.b = design_peak_filter(in, o);
    o.cascade.filters = 2;
    r.c = design_peak_filter(in, o);
    o.cascade.compensator = true;
    r.d = design_peak_filter(in, o);
    return r;
  }();
  return ds;
}

}  // namespace

TEST(Cascade, DefaultOptionsAreThePapersDesign) {
  const Options o;
  EXPECT_FALSE(o.cascade.enabled());
  const DesignResult& a = designs().a;
  ASSERT_TRUE(a.feasible());
  EXPECT_FALSE(a.cascade.has_value());
  // The paper's design on this case (test_design_public.cpp holds its acceptance).
  EXPECT_NEAR(a.filter.omega_rad_s, ts::kOmegaExpected, 1e-4 * ts::kOmegaExpected);
  EXPECT_GE(a.alpha.value, 0.97 * ts::kAlphaStar);
}

TEST(Cascade, StartsFromThePapersFilterAndNeverEndsBelowIt) {
  const Designs& ds = designs();
  for (const DesignResult* r : {&ds.b, &ds.c, &ds.d}) {
    ASSERT_TRUE(r->feasible()) << r->reason;
    ASSERT_TRUE(r->cascade.has_value());
    const CascadeSummary& c = *r->cascade;
    ASSERT_FALSE(c.stages.empty());
    EXPECT_EQ(c.stages.front().what, "single filter (paper)");
    // The start is exactly the paper's design (the K = 1 path): same alpha as (a).
    EXPECT_NEAR(c.alpha_single, ds.a.alpha.value, 1e-9 * ds.a.alpha.value);
    EXPECT_GE(r->alpha.value, ds.a.alpha.value);
    for (std::size_t i = 1; i < c.stages.size(); ++i) EXPECT_GE(c.stages[i].alpha, c.stages[i - 1].alpha);
  }
  // Each variant contains the previous one's freedom: never below it.
  EXPECT_GE(ds.c.alpha.value, ds.b.alpha.value * (1.0 - 1e-9));
  EXPECT_GE(ds.d.alpha.value, ds.c.alpha.value * (1.0 - 1e-9));
}

TEST(Cascade, ConstraintsHoldWhenEvaluatedIndependently) {
  const Options o = public_options();
  const ts::IndependentEvaluator ev = evaluator(o);
  for (const DesignResult* r : {&designs().b, &designs().c, &designs().d}) {
    const Cascade& c = r->cascade->sections;
    const ts::IndependentCheck chk = ev.check_with([&](double w) { return own_cascade(c, w); }, r->alpha.value);
    EXPECT_LE(chk.worst19, 1e-9) << "eq. 19 at " << chk.f19 << " Hz";
    EXPECT_LE(chk.worst20, 1e-9) << "eq. 20 at " << chk.f20 << " Hz";
    EXPECT_LE(chk.worst21, 1e-9);
    EXPECT_LE(own_params_22(c, o.beta), 1e-12);
    // alpha is what the cascade supports (eq. 19's bound), not more.
    EXPECT_LE(r->alpha.value, chk.alpha_bound * (1.0 + 1e-9));
    EXPECT_GE(r->alpha.value, chk.alpha_bound * (1.0 - 1e-6));
    for (const FilterSection& s : c) {
      if (s.kind == FilterSection::Kind::Peak) {  // tuned omega within +-5 % of its line
        EXPECT_GE(s.omega_rad_s, s.line_omega_rad_s * (1.0 - o.cascade.omega_band) * (1.0 - 1e-12));
        EXPECT_LE(s.omega_rad_s, s.line_omega_rad_s * (1.0 + o.cascade.omega_band) * (1.0 + 1e-12));
        EXPECT_GT(s.rho, 0.0);
      } else {
        const double ratio = s.w_p_rad_s / s.w_z_rad_s;
        EXPECT_LE(ratio, o.cascade.compensator_max_ratio * (1.0 + 1e-9));
        EXPECT_GE(ratio, 1.0 / o.cascade.compensator_max_ratio * (1.0 - 1e-9));
        const double fc = 2.0 * M_PI * ev.f_c_hz();
        EXPECT_GE(std::min(s.w_z_rad_s, s.w_p_rad_s), o.cascade.compensator_band[0] * fc * (1.0 - 1e-6));
        EXPECT_LE(std::max(s.w_z_rad_s, s.w_p_rad_s), o.cascade.compensator_band[1] * fc * (1.0 + 1e-6));
      }
    }
  }
}

TEST(Cascade, BetweenTheFrfPointsTheStabilityConditionsStillHold) {
  // Eqs. 20-21 are imposed on the FRF points only; on a 10x denser grid (P and C interpolated as
  // eq. 29 does) the cascade's loop stays outside the circle (with 2 % of r_m) and |1 + L| > 0.
  for (const DesignResult* r : {&designs().c, &designs().d}) {
    EXPECT_LE(worst_circle_between(r->cascade->sections, 0.0, INFINITY, 10), 0.02);
  }
}

TEST(Cascade, NoBetterFeasiblePointNearTheDesign) {
  // Random search (seeded) around the (d) design: every section's coefficients perturbed by up to
  // +-2 % (omega by up to +-0.5 %), each point evaluated directly; none that meets eqs. 20-22 (and
  // stays in the bands) supports an alpha 2 % above the design's.
  const Options o = public_options();
  const ts::IndependentEvaluator ev = evaluator(o);
  const DesignResult& r = designs().d;
  const Cascade& best = r.cascade->sections;
  std::mt19937 rng(20);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int feasible = 0, better = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    Cascade c = best;
    for (FilterSection& s : c) {
      if (s.kind == FilterSection::Kind::Peak) {
        s.omega_rad_s *= 1.0 + 0.005 * u(rng);
        s.rho = std::min(1.0, s.rho * (1.0 + 0.02 * u(rng)));
        s.eta *= 1.0 + 0.02 * u(rng);
      } else {
        s.w_z_rad_s *= 1.0 + 0.02 * u(rng);
        s.w_p_rad_s *= 1.0 + 0.02 * u(rng);
      }
    }
    bool in_bands = own_params_22(c, o.beta) <= 0.0;
    for (const FilterSection& s : c)
      if (s.kind == FilterSection::Kind::Peak)
        in_bands = in_bands && std::abs(s.omega_rad_s / s.line_omega_rad_s - 1.0) <= o.cascade.omega_band;
      else
        in_bands = in_bands && s.w_p_rad_s / s.w_z_rad_s <= o.cascade.compensator_max_ratio &&
                   s.w_z_rad_s / s.w_p_rad_s <= o.cascade.compensator_max_ratio;
    if (!in_bands) continue;
    const ts::IndependentCheck chk = ev.check_with([&](double w) { return own_cascade(c, w); }, 0.0);
    if (chk.worst20 > 0.0 || chk.worst21 > 0.0) continue;
    ++feasible;
    if (chk.alpha_bound > 1.02 * r.alpha.value) ++better;
  }
  EXPECT_GT(feasible, 100);  // the search did look at feasible points
  EXPECT_EQ(better, 0);
}

TEST(Cascade, MeasuredGoalOnThePublicCase) {
  // Issue 20's goal: (d) at least 40 % lower eq. 29 x RMS than the paper's filter on this case; (b)-(d)
  // never above (a) (the same cascade code on other data can only tie it).
  const Designs& ds = designs();
  ASSERT_TRUE(ds.a.rms_with && ds.b.rms_with && ds.c.rms_with && ds.d.rms_with);
  const double a = (*ds.a.rms_with)(0);
  EXPECT_LE((*ds.d.rms_with)(0), 0.6 * a);
  EXPECT_LE((*ds.b.rms_with)(0), a * 1.001);
  EXPECT_LE((*ds.c.rms_with)(0), a * 1.001);
  EXPECT_GT(ds.d.cascade->sections.size(), 2u);  // two peaks and the compensator
}

TEST(Cascade, PredictionWithACascadeOfOnePeakIsThePapersPrediction) {
  const auto& pc = ts::public_case();
  Eq29Predictor pred(pc.plant, pc.controller);
  const PeakFilter p{41.0, 0.5, 0.05};
  const Vec6 single = pooled_rms(pred.predict(pc.errors, 0, p));
  Eq29Predictor::CascadeBank bank;
  bank[0] = {FilterSection::peak(p, 41.0)};
  const Vec6 cascade = pooled_rms(pred.predict_cascades(pc.errors, bank));
  for (int a = 0; a < kNumAxes; ++a) EXPECT_NEAR(cascade(a), single(a), 1e-12 * single(a));
  // A lead/lag with w_z = w_p is the identity: the prediction without any filter.
  bank[0] = {FilterSection::lead(100.0, 100.0)};
  const Vec6 none = pooled_rms(pred.predict_cascades(pc.errors, bank));
  const Vec6 measured = pooled_rms(pc.errors);
  for (int a = 0; a < kNumAxes; ++a) EXPECT_NEAR(none(a), measured(a), 1e-9 * measured(a));
}

TEST(Cascade, DirectCheckSeesAViolatingCascade) {
  // The checker is not vacuous: a lag (w_p / w_z = 1/6) around crossover lowers |1 + L| there.
  const DesignResult& r = designs().d;
  const auto& pc = ts::public_case();
  const Options o = public_options();
  const DesignGrid g = make_design_grid(pc.plant, pc.controller, pc.disturbance, 0, r.filter.omega_rad_s, o);
  Cascade c = r.cascade->sections;
  EXPECT_TRUE(check_cascade(g, c, r.alpha.value).holds());
  c.push_back(FilterSection::lead(2.0 * M_PI * 60.0, 2.0 * M_PI * 10.0));  // a lag
  const ConstraintCheck bad = check_cascade(g, c, r.alpha.value);
  EXPECT_FALSE(bad.holds());
  EXPECT_GT(bad.ws_19.violations + bad.circle_20.violations + bad.gershgorin_21.violations, 0) << bad.violation_summary();
  // eq. 22 of a peak section
  Cascade p = r.cascade->sections;
  p[0].eta = p[0].rho;  // rho / eta = 1 < beta
  EXPECT_GT(check_cascade(g, p, r.alpha.value).params_22, 0.0);
}

TEST(Cascade, OptionsAreValidated) {
  Options o;
  o.cascade.filters = 5;
  EXPECT_THROW(o.validate(), std::invalid_argument);
  o.cascade.filters = 2;
  o.cascade.omega_band = 0.0;
  EXPECT_THROW(o.validate(), std::invalid_argument);
  o.cascade.omega_band = 0.05;
  o.cascade.compensator_max_ratio = 1.0;
  EXPECT_THROW(o.validate(), std::invalid_argument);
  o.cascade.compensator_max_ratio = 3.0;
  EXPECT_NO_THROW(o.validate());
  for (double bad : {-1e-9, 1.0, static_cast<double>(NAN), static_cast<double>(INFINITY)}) {
    o.cascade.joint_min_gain = bad;
    EXPECT_THROW(o.validate(), std::invalid_argument) << bad;
  }
  o.cascade.joint_min_gain = 0.0;  // every joint step that raises alpha at all continues (before 2026-12-22)
  EXPECT_NO_THROW(o.validate());
}

namespace {
// This file's own generalized Nyquist count: det(I + P C F) / det(I + P C) by cofactor-free Gaussian
// elimination with complete pivoting (not Eigen's LU), winding summed over the grid as in mimo.h.
cd own_det(Mat6c A) {
  cd det = 1.0;
  for (int c = 0; c < 6; ++c) {
    int pr = c, pc = c;
    for (int i = c; i < 6; ++i)
      for (int j = c; j < 6; ++j)
        if (std::abs(A(i, j)) > std::abs(A(pr, pc))) {
          pr = i;
          pc = j;
        }
    if (pr != c) { A.row(pr).swap(A.row(c)); det = -det; }
    if (pc != c) { A.col(pc).swap(A.col(c)); det = -det; }
    det *= A(c, c);
    for (int i = c + 1; i < 6; ++i) A.row(i) -= (A(i, c) / A(c, c)) * A.row(c);
  }
  return det;
}
}  // namespace

TEST(CascadeMimo, IdentityFiltersChangeNothing) {
  const auto& pc = ts::public_case();
  CascadeSet none;
  const MimoCheck m = check_mimo(pc.plant, pc.controller, none);
  EXPECT_TRUE(m.stable()) << m.summary();
  EXPECT_EQ(m.encirclement_change, 0);
  EXPECT_NEAR(m.min_sv, m.min_sv_plain, 1e-12);
  // The min singular value against an independent bound: sigma_min(A) <= |det A|^(1/6) (product of the six).
  const Mat6c A = Mat6c::Identity() + pc.plant.P[0] * pc.controller.C[0].asDiagonal();
  EXPECT_LE(m.min_sv_plain, std::pow(std::abs(own_det(A)), 1.0 / 6.0) * (1.0 + 1e-9));
}

TEST(CascadeMimo, TheDesignedCascadesKeepTheLoopStableAndAnUnstableOneIsSeen) {
  const auto& pc = ts::public_case();
  CascadeSet set;
  set[0] = designs().d.cascade->sections;
  const MimoCheck m = check_mimo(pc.plant, pc.controller, set);
  EXPECT_TRUE(m.resolved) << m.summary();
  EXPECT_EQ(m.encirclement_change, 0) << m.summary();
  // Independent winding of the same ratio.
  double phase = 0.0;
  cd prev;
  for (std::size_t k = 0; k < pc.plant.size(); ++k) {
    const double w = 2.0 * M_PI * pc.plant.freq_hz[k];
    const Mat6c PC = pc.plant.P[k] * pc.controller.C[k].asDiagonal();
    Vec6c F = Vec6c::Ones();
    F(0) = own_cascade(set[0], w);
    const cd r = own_det(Mat6c::Identity() + PC * F.asDiagonal()) / own_det(Mat6c::Identity() + PC);
    phase += k == 0 ? std::arg(r) : std::arg(r / prev);
    prev = r;
  }
  phase -= std::arg(prev);
  EXPECT_NEAR(m.winding_turns, phase / (2.0 * M_PI), 1e-9);
  // A lead/lag of gain 100 above ~2 Hz on every axis: far beyond any gain margin; the check must not
  // call it stable (the ratio is far from 1 at the grid's end: not resolved, or an encirclement).
  CascadeSet bad;
  for (auto& c : bad) c = {FilterSection::lead(2.0 * M_PI * 2.0, 2.0 * M_PI * 2.0 * 100.0)};
  const MimoCheck mb = check_mimo(pc.plant, pc.controller, bad);
  EXPECT_FALSE(mb.stable()) << mb.summary();
  // A peak of gain 100 at the x crossover (30 Hz), 1 at both grid ends: resolved, and the loop encircles.
  CascadeSet peak;
  peak[0] = {FilterSection::peak(PeakFilter{2.0 * M_PI * 30.0, 1.0, 0.01}, 2.0 * M_PI * 30.0)};
  const MimoCheck mp = check_mimo(pc.plant, pc.controller, peak);
  EXPECT_TRUE(mp.resolved) << mp.summary();
  EXPECT_NE(mp.encirclement_change, 0) << mp.summary();
  EXPECT_FALSE(mp.stable());
}

namespace {
// K peaks, omega tuned, and a lead/lag per axis on the public case's settings.
Options cascade_options(int k) {
  Options o = public_options();
  o.cascade.filters = k;
  o.cascade.tune_omega = o.cascade.compensator = true;
  return o;
}
}  // namespace

TEST(CascadeMimo, ThreePeaksAndALeadOnXAndYKeepTheMimoLoopStable) {
  // Without the axis' own Nyquist count in the acceptance, a third peak near the x crossover (gain ~80 at
  // 24 Hz) met eqs. 19-22 on every FRF point and still circled -1: the MIMO check found det(I + P C F)
  // circling the origin twice more. Every accepted iterate now keeps the count.
  const Options o = cascade_options(3);
  DesignHooks no_pred;
  no_pred.predict_rms = false;
  const MultiAxisResult m = design_axes(public_input(), {0, 1}, o, no_pred);
  ASSERT_EQ(m.axes.size(), 2u);
  for (const DesignResult& r : m.axes) EXPECT_TRUE(r.feasible()) << r.reason;
  EXPECT_TRUE(m.mimo.stable()) << m.mimo.summary();
  EXPECT_GT(m.axes[0].alpha.value, designs().a.alpha.value);
  // design_axes computes the error spectra once for all axes: each axis' design is exactly the one
  // design_peak_filter makes for that axis alone.
  for (const DesignResult& r : m.axes) {
    DesignInput in = public_input();
    in.axis = r.axis;
    const DesignResult alone = design_peak_filter(in, o, no_pred);
    EXPECT_EQ(alone.alpha.value, r.alpha.value) << axis_name(r.axis);
    ASSERT_TRUE(alone.cascade && r.cascade);
    ASSERT_EQ(alone.cascade->sections.size(), r.cascade->sections.size());
    for (std::size_t i = 0; i < r.cascade->sections.size(); ++i) {
      EXPECT_EQ(alone.cascade->sections[i].omega_rad_s, r.cascade->sections[i].omega_rad_s);
      EXPECT_EQ(alone.cascade->sections[i].eta, r.cascade->sections[i].eta);
      EXPECT_EQ(alone.cascade->sections[i].w_p_rad_s, r.cascade->sections[i].w_p_rad_s);
    }
  }
  // The MIMO margin figure against Eigen's Jacobi SVD at every point (check_mimo takes it from the
  // largest eigenvalue of (A^-1)^H A^-1).
  const auto& pc = ts::public_case();
  double sv_min = INFINITY, sv_plain = INFINITY;
  for (std::size_t k = 0; k < pc.plant.size(); ++k) {
    const double w = 2.0 * M_PI * pc.plant.freq_hz[k];
    Vec6c F;
    for (int a = 0; a < kNumAxes; ++a) F(a) = own_cascade(m.filters[static_cast<std::size_t>(a)], w);
    const Mat6c PC = pc.plant.P[k] * pc.controller.C[k].asDiagonal();
    sv_min = std::min(sv_min, Eigen::JacobiSVD<Mat6c>(Mat6c::Identity() + PC * F.asDiagonal()).singularValues().minCoeff());
    sv_plain = std::min(sv_plain, Eigen::JacobiSVD<Mat6c>(Mat6c::Identity() + PC).singularValues().minCoeff());
  }
  EXPECT_NEAR(m.mimo.min_sv, sv_min, 1e-9 * sv_min);
  EXPECT_NEAR(m.mimo.min_sv_plain, sv_plain, 1e-9 * sv_plain);
}

// design_axes designs the axes in parallel threads (options.parallel_axes, the default): the result is
// bit for bit the serial one (every axis' alpha, sections, notes, counters, peak checks; the MIMO
// figures), three axes asked in the order y, x, z.
TEST(CascadeMimo, AxesInParallelThreadsGiveTheSerialResultBitForBit) {
  const Options o = cascade_options(2);
  DesignHooks no_pred;
  no_pred.predict_rms = false;
  Options serial = o;
  serial.parallel_axes = false;
  const std::vector<int> axes = {1, 0, 2};
  const MultiAxisResult p = design_axes(public_input(), axes, o, no_pred);
  const MultiAxisResult s = design_axes(public_input(), axes, serial, no_pred);
  ASSERT_EQ(p.axes.size(), 3u);
  ASSERT_EQ(s.axes.size(), 3u);
  for (std::size_t i = 0; i < axes.size(); ++i) {
    const DesignResult &a = p.axes[i], &b = s.axes[i];
    EXPECT_EQ(a.axis, axes[i]);
    EXPECT_EQ(b.axis, axes[i]);
    EXPECT_EQ(a.status, b.status);
    EXPECT_EQ(a.alpha.value, b.alpha.value);
    EXPECT_EQ(a.filter.omega_rad_s, b.filter.omega_rad_s);
    EXPECT_EQ(a.filter.rho, b.filter.rho);
    EXPECT_EQ(a.filter.eta, b.filter.eta);
    EXPECT_EQ(a.warnings, b.warnings);
    EXPECT_EQ(a.peak.between_points.amplitude, b.peak.between_points.amplitude);
    EXPECT_EQ(a.peak.bin_peaks_hz, b.peak.bin_peaks_hz);
    const Cascade ca = result_sections(a), cb = result_sections(b);
    ASSERT_EQ(ca.size(), cb.size());
    for (std::size_t j = 0; j < ca.size(); ++j) {
      EXPECT_EQ(ca[j].kind, cb[j].kind);
      EXPECT_EQ(ca[j].omega_rad_s, cb[j].omega_rad_s);
      EXPECT_EQ(ca[j].rho, cb[j].rho);
      EXPECT_EQ(ca[j].eta, cb[j].eta);
      EXPECT_EQ(ca[j].w_z_rad_s, cb[j].w_z_rad_s);
      EXPECT_EQ(ca[j].w_p_rad_s, cb[j].w_p_rad_s);
    }
    ASSERT_EQ(a.cascade.has_value(), b.cascade.has_value());
    if (a.cascade) {
      EXPECT_EQ(a.cascade->socps, b.cascade->socps);
      EXPECT_EQ(a.cascade->accepted, b.cascade->accepted);
      EXPECT_EQ(a.cascade->notes, b.cascade->notes);
    }
  }
  EXPECT_EQ(p.mimo.summary(), s.mimo.summary());
  EXPECT_EQ(p.mimo.min_sv, s.mimo.min_sv);
  // The first axis' caller mistake is the one thrown, as serially (an axis given twice is found first).
  EXPECT_THROW(design_axes(public_input(), {0, 1, 0}, o, no_pred), std::invalid_argument);
}

namespace {
// A peak placed at the geometric middle of two FRF points near f_hz, of width eta.
FilterSection peak_between_points(double f_hz, double rho, double eta) {
  const auto& f = ts::public_case().plant.freq_hz;
  const std::size_t k = static_cast<std::size_t>(std::lower_bound(f.begin(), f.end(), f_hz) - f.begin());
  const double w = 2.0 * M_PI * std::sqrt(f[k] * f[k + 1]);
  return FilterSection::peak(PeakFilter{w, rho, eta}, w);
}
// The twin's own count (twin/nyquist.h: another implementation, adaptive refinement, its Tustin
// realization of the peak at 10 kHz) of x's filter in the full loop.
bool twin_says_stable(const FilterSection& s) {
  const auto& pc = ts::public_case();
  std::vector<Mat6c> L0;
  for (std::size_t k = 0; k < pc.plant.size(); ++k) L0.push_back(pc.plant.P[k] * pc.controller.C[k].asDiagonal());
  std::array<twin::FilterChain, kNumAxes> chains;
  chains[0] = {twin::peak_filter_section_model(s.as_peak(), 1e-4)};
  return twin::mimo_winding_change(pc.plant.freq_hz, L0, chains, 1e-4).stable();
}
// x's cascade {s}: the MIMO check (resolved, and stable as said), the twin's count and the growth's
// check of a running cascade ("not grown" where unstable) all give the same verdict.
void expect_verdict(const FilterSection& s, bool stable) {
  const auto& pc = ts::public_case();
  CascadeSet set;
  set[0] = {s};
  const MimoCheck m = check_mimo(pc.plant, pc.controller, set);
  EXPECT_TRUE(m.resolved) << m.summary();
  EXPECT_EQ(m.stable(), stable) << m.summary();
  EXPECT_EQ(twin_says_stable(s), stable);
  const Options o = public_options();
  const DesignGrid g = make_design_grid(pc.plant, pc.controller, pc.disturbance, 0, s.omega_rad_s, o);
  const CascadeSummary grown = grow_cascade(g, {s}, o);
  bool refused = false;
  for (const std::string& n : grown.notes) refused = refused || n.find("not grown") != std::string::npos;
  EXPECT_EQ(refused, !stable) << (grown.notes.empty() ? "" : grown.notes.front());
}
void expect_shown_stable(const FilterSection& s) { expect_verdict(s, true); }
}  // namespace

TEST(CascadeBetweenPoints, APeakTheFrfPointsDoNotSeeIsEvaluatedBetweenThem) {
  // Gain 5000 at the x crossover (~30 Hz), half-width 0.006 Hz between two FRF points 0.19 Hz apart:
  // the FRF points see at most a fifteenth of its gain, and the loop's large excursion between them
  // circles -1. Evaluated between the points (the count is resolved there now, not just "unresolved"),
  // the MIMO check and the growth's own check refuse it, as the twin's independent count does.
  const FilterSection s = peak_between_points(30.0, 1.0, 2e-4);
  const auto& pc = ts::public_case();
  for (std::size_t i = 0; i < pc.plant.size(); ++i)
    ASSERT_LT(std::abs(own_section(s, 2.0 * M_PI * pc.plant.freq_hz[i])), 0.07 * s.rho / s.eta) << pc.plant.freq_hz[i] << " Hz";
  expect_verdict(s, false);
}

TEST(CascadeBetweenPoints, APeakSharperThanTheGridWhereTheLoopIsLargeIsShownStable) {
  // Gain 1000, half-width 0.0004 Hz at 7.49 Hz, between two FRF points 0.047 Hz apart, where |L0| ~ 6:
  // the filter's phase swings by ~180 degrees from one FRF point to the next, so the points alone cannot
  // say how r turned (unresolved). Between the points (the peak exactly, L0 smooth there) the loop's
  // circle L0 F stays at |L| >= 6, far from -1: stable, as the twin's count says.
  expect_shown_stable(peak_between_points(7.49, 0.05, 5e-5));
}

TEST(CascadeBetweenPoints, ANarrowPeakWhereTheLoopIsSmoothAndLargeIsShownStable) {
  // tight_margins' second peak (7.49 Hz, rho 0.016, eta 0.005: 0.8 FRF intervals) on this case's x axis,
  // where |L0| ~ 6 and its phase moves 0.4 deg per FRF interval: the peak's circle L0 F stays far from
  // -1, and the checks show it (the twin's count agrees). On a dense grid (P and C interpolated as eq.
  // 29 does) the circle condition holds too.
  const FilterSection s = peak_between_points(7.49, 0.016, 0.005);
  expect_shown_stable(s);
  EXPECT_LT(worst_circle_between({s}, 7.0, 8.0, 50), 0.0);
}
