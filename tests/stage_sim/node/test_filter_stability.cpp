// The twin's stability verdict on received filter sets (stage_sim/node/node_filter_check.h, step 5)
// against brute force: the eigenvalues of the twin's closed loop built by dense_closed_loop from the
// peak-filter settings (twin/closed_loop.h; the check itself builds its model from the realized
// chains and counts on the FRF). A set that is unstable in truth must never be accepted.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>

#include "stage_sim/node/node_filter_check.h"
#include "twin/closed_loop.h"
#include "twin/filter_chain.h"
#include "twin/controller.h"
#include "twin/identification.h"
#include "twin/lti.h"
#include "twin/margins.h"
#include "twin/peak_filter_section.h"
#include "twin/scenario.h"

using namespace scantwin;
using namespace scantwin::net;

namespace {

struct Frf {
  PlantFrf plant;
  ControllerFrf controller;
};

ControllerFrf controller_on(const twin::Scenario& s, const std::vector<double>& grid) {
  twin::DiagonalController c(s.controller);
  ControllerFrf r;
  r.freq_hz = grid;
  for (double f : grid) r.C.push_back(c.discrete_frf(f));
  return r;
}
// The default scenario's analytic FRF (ZOH plant incl. delay) on the paper's grid.
const Frf& analytic_frf() {
  static const Frf f = [] {
    const twin::Scenario s = twin::default_scenario();
    const auto grid = log_frequency_grid_hz(1.0, 500.0, 1000);
    return Frf{twin::analytic_discrete_frf(s, grid), controller_on(s, grid)};
  }();
  return f;
}
// What `stage_sim serve` checks on: the FRF it identified itself (noise, quantization, multisine).
const Frf& identified_frf() {
  static const Frf f = [] {
    const twin::Scenario s = twin::default_scenario();
    const twin::IdentificationResult id = twin::identify_plant(s);
    return Frf{id.measured, controller_on(s, id.measured.freq_hz)};
  }();
  return f;
}

const twin::Scenario& model() {
  static const twin::Scenario s = twin::default_scenario();
  return s;
}

// Truth: closed-loop eigenvalues outside the unit circle, and the spectral radius.
struct Truth {
  int outside = 0;
  double radius = 0.0;
};
Truth truth_of(const FilterSetMsg& set) {
  std::vector<twin::PeakFilterSetting> f;
  for (int l = 0; l < kNumAxes; ++l)
    for (std::size_t i = 0; i < set.axes[l].filters.size(); ++i) f.push_back({l, i, set.axes[l].filters[i]});
  const Eigen::VectorXcd ev = twin::eigenvalues_balanced(twin::dense_closed_loop(model(), f).A);
  Truth t;
  for (Eigen::Index i = 0; i < ev.size(); ++i) {
    t.outside += std::abs(ev(i)) > 1.0 ? 1 : 0;
    t.radius = std::max(t.radius, std::abs(ev(i)));
  }
  return t;
}

bool has(const std::string& s, const char* w) { return s.find(w) != std::string::npos; }
// The reason is the stability step's (5), not a margin's (3, 4).
bool stability_rejection(const stage_sim::FilterCheckResult& r) {
  return !r.accepted && (has(r.reason, "unstable") || has(r.reason, "stability not verifiable"));
}

FilterSetMsg one_filter(int axis, double f_hz, double rho, double eta) {
  FilterSetMsg s;
  s.design_id = 9;
  s.designer = "test";
  s.axes[axis].filters.push_back(PeakFilter{2 * M_PI * f_hz, rho, eta});
  return s;
}

// Eqs. 14-15 written out here, independently of twin/margins.cpp.
std::pair<double, double> circle(double gm_db, double pm_deg) {
  const double g = std::pow(10.0, gm_db / 20.0), c = std::cos(pm_deg * M_PI / 180.0);
  const double den = 2.0 * g * (g * c - 1.0);
  return {(g * g - 1.0) / den, ((g - 1.0) * (g - 1.0) + 2.0 * g * (1.0 - c)) / den};
}

// Eq. 20 at every FRF point on every filtered axis (the realized filters, circle of eqs. 14-15).
bool circle_clear(const Frf& f, const FilterSetMsg& set) {
  const auto [sigma, rm] = circle(4.0, 20.0);
  const double Ts = model().control_period_s();
  for (int l = 0; l < kNumAxes; ++l) {
    if (set.axes[l].filters.empty()) continue;
    for (std::size_t k = 0; k < f.plant.size(); ++k) {
      cdouble L = f.plant.P[k](l, l) * f.controller.C[k](l);
      for (const auto& p : set.axes[l].filters) L *= twin::peak_filter_section_frf(p, Ts, 2 * M_PI * f.plant.freq_hz[k]);
      if (std::abs(L + sigma) < rm) return false;
    }
  }
  return true;
}

struct Audit {
  int sets = 0, truth_unstable = 0, truth_stable = 0, ambiguous = 0;
  int accepted_unstable = 0;          // must stay 0
  int passed_stability_unstable = 0;  // step 5 let an unstable set through to 3, 4: must stay 0
  int stability_rejected_stable = 0;  // conservatism of step 5
  int rejected_stable = 0;            // conservatism of the whole check (margins included)
  int accepted = 0;
  int count_mismatch = 0;             // MIMO count of poles outside vs the eigenvalues
  int circle_clear_unstable = 0;      // unstable, yet eq. 20 holds at every grid point: what the margins alone let through
  double max_ms = 0.0, sum_ms = 0.0;
};

Audit audit(const Frf& frf, int n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const double Ts = model().control_period_s();
  Audit a;
  for (int t = 0; t < n; ++t) {
    FilterSetMsg set;
    set.design_id = static_cast<std::uint32_t>(t + 1);
    set.designer = "audit";
    const int n_axes = 1 + static_cast<int>(u01(rng) * 2.0);  // 1 or 2 axes
    for (int j = 0; j < n_axes; ++j) {
      const int l = static_cast<int>(u01(rng) * kNumAxes) % kNumAxes;
      const int n_f = 1 + static_cast<int>(u01(rng) * 2.0);
      for (int i = 0; i < n_f; ++i) {
        const double f_hz = 2.0 * std::pow(200.0, u01(rng));  // 2 .. 400 Hz
        const double rho = std::pow(10.0, -2.5 + 2.5 * u01(rng));  // 0.003 .. 1
        const double gain = std::pow(10.0, 0.05 + 1.95 * u01(rng));  // rho / eta: 1.1 .. 100
        set.axes[l].filters.push_back(PeakFilter{2 * M_PI * f_hz, rho, rho / gain});
      }
    }
    const auto t0 = std::chrono::steady_clock::now();
    const auto r = stage_sim::check_filter_set(set, frf.plant, frf.controller, Ts, {}, model());
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    a.max_ms = std::max(a.max_ms, ms);
    a.sum_ms += ms;
    ++a.sets;
    const Truth tr = truth_of(set);
    if (std::abs(tr.radius - 1.0) < 1e-7) {  // too close to call for the brute force itself
      ++a.ambiguous;
      continue;
    }
    const bool unstable = tr.radius > 1.0;
    (unstable ? a.truth_unstable : a.truth_stable)++;
    if (unstable && circle_clear(frf, set)) ++a.circle_clear_unstable;
    a.accepted += r.accepted ? 1 : 0;
    if (unstable && r.accepted) {
      ++a.accepted_unstable;
      ADD_FAILURE() << "accepted an unstable set (radius " << tr.radius << "): " << r.figures();
    }
    if (unstable && !stability_rejection(r)) {
      ++a.passed_stability_unstable;
      ADD_FAILURE() << "step 5 passed an unstable set (radius " << tr.radius << "): " << r.reason;
    }
    if (!unstable && stability_rejection(r)) ++a.stability_rejected_stable;
    if (!unstable && !r.accepted) ++a.rejected_stable;
    // Where the MIMO count rejected, it counted the poles the eigenvalues show.
    if (!r.accepted && has(r.reason, "det(I + P C F)") && r.mimo.unstable_poles_added() != tr.outside) {
      ++a.count_mismatch;
      ADD_FAILURE() << "MIMO count " << r.mimo.unstable_poles_added() << " vs " << tr.outside << " eigenvalues outside";
    }
  }
  std::printf(
      "audit: %d sets (%d unstable, %d stable, %d too close to call); accepted %d; accepted but unstable %d; "
      "stability step passed but unstable %d; conservatism: stable but rejected by step 5 %d (%.1f %% of stable), "
      "by the whole check (margins incl.) %d; unstable sets that clear the margin circle at every FRF point %d; "
      "check time mean %.1f ms, max %.1f ms\n",
      a.sets, a.truth_unstable, a.truth_stable, a.ambiguous, a.accepted, a.accepted_unstable,
      a.passed_stability_unstable, a.stability_rejected_stable,
      100.0 * a.stability_rejected_stable / std::max(1, a.truth_stable), a.rejected_stable, a.circle_clear_unstable,
      a.sum_ms / a.sets, a.max_ms);
  return a;
}

}  // namespace

// The defect the margins missed: on the default analytic FRF an x peak at 80 Hz (rho 0.3, eta 0.02)
// stays outside the 4 dB / 20 deg circle at every grid point, yet the loop has two more crossovers
// and two closed-loop poles outside the unit circle.
TEST(FilterStability, The80HzPeakThatClearsTheMarginCircleIsRejectedForItsEncirclement) {
  const Frf& f = analytic_frf();
  const FilterSetMsg set = one_filter(0, 80.0, 0.3, 0.02);
  const double Ts = model().control_period_s();
  // Premise: eq. 20 holds at every FRF point (circle written out here, the realized filter).
  const auto [sigma, rm] = circle(4.0, 20.0);
  double dmin = INFINITY;
  for (std::size_t k = 0; k < f.plant.size(); ++k) {
    const cdouble L = f.plant.P[k](0, 0) * f.controller.C[k](0) *
                      twin::peak_filter_section_frf(set.axes[0].filters[0], Ts, 2 * M_PI * f.plant.freq_hz[k]);
    dmin = std::min(dmin, std::abs(L + sigma) - rm);
  }
  ASSERT_GT(dmin, 0.0) << "test premise: the margin circle is clear at every point";
  // ... and eq. 21 over [0.5, 2) f_c (f_c: first gain crossover of P_xx C_x, found here).
  double fc = 0.0;
  for (std::size_t k = 0; k + 1 < f.plant.size() && fc == 0.0; ++k)
    if (std::abs(f.plant.P[k](0, 0) * f.controller.C[k](0)) >= 1.0 &&
        std::abs(f.plant.P[k + 1](0, 0) * f.controller.C[k + 1](0)) < 1.0)
      fc = f.plant.freq_hz[k];
  ASSERT_GT(fc, 0.0);
  double slack = INFINITY;
  for (std::size_t k = 0; k < f.plant.size(); ++k) {
    const double fk = f.plant.freq_hz[k];
    if (fk < 0.5 * fc || fk >= 2.0 * fc) continue;
    const cdouble L = f.plant.P[k](0, 0) * f.controller.C[k](0) *
                      twin::peak_filter_section_frf(set.axes[0].filters[0], Ts, 2 * M_PI * fk);
    slack = std::min(slack, std::abs(1.0 + L) - twin::interaction_index(f.plant.P[k]) * std::abs(L));
  }
  ASSERT_GT(slack, 0.0) << "test premise: the Gershgorin bands exclude -1";
  const Truth tr = truth_of(set);
  ASSERT_EQ(tr.outside, 2) << "test premise: two closed-loop poles outside the unit circle";
  const auto r = stage_sim::check_filter_set(set, f.plant, f.controller, Ts, {}, model());
  EXPECT_FALSE(r.accepted);
  EXPECT_TRUE(has(r.reason, "unstable")) << r.reason;
  EXPECT_TRUE(has(r.reason, "winds -2 times around the origin")) << r.reason;
  EXPECT_TRUE(has(r.reason, "2 closed-loop pole(s) moved outside the unit circle")) << r.reason;
  EXPECT_EQ(r.reason.find('\n'), std::string::npos);
  EXPECT_TRUE(r.mimo.resolved);
  EXPECT_EQ(r.mimo.unstable_poles_added(), 2);
  // On the FRF the twin identified itself, the same verdict.
  const Frf& m = identified_frf();
  const auto ri = stage_sim::check_filter_set(set, m.plant, m.controller, Ts, {}, model());
  EXPECT_FALSE(ri.accepted);
  EXPECT_TRUE(has(ri.reason, "winds -2 times around the origin")) << ri.reason;
}

// A stable set passes step 5 with its figures: counts 0, the model's spectral radius below 1 and
// equal to the brute force's.
TEST(FilterStability, AStableSetCarriesItsFigures) {
  const Frf& f = analytic_frf();
  const FilterSetMsg set = one_filter(0, 10.0, 0.3, 0.02);
  const auto r = stage_sim::check_filter_set(set, f.plant, f.controller, model().control_period_s(), {}, model());
  ASSERT_TRUE(r.accepted) << r.reason;
  EXPECT_TRUE(r.mimo.resolved);
  EXPECT_EQ(r.mimo.encirclement_change, 0);
  EXPECT_TRUE(r.axes[0].siso.resolved);
  EXPECT_EQ(r.axes[0].siso.encirclement_change, 0);
  ASSERT_TRUE(r.model_checked);
  EXPECT_NEAR(r.model.spectral_radius, truth_of(set).radius, 1e-11);
  EXPECT_LT(r.model.spectral_radius, 1.0);
  EXPECT_TRUE(has(r.figures(), "spectral radius")) << r.figures();
}

// Seeded random sets (omega 2 .. 400 Hz, rho 0.003 .. 1, gains 1.1 .. 100, 1-2 axes, 1-2 filters
// each) against the eigenvalues: zero accepted-but-unstable; the conservatism is printed.
TEST(FilterStability, RandomAuditOnTheAnalyticFrfAcceptsNoUnstableSet) {
  const Audit a = audit(analytic_frf(), 300, 20261222);
  EXPECT_EQ(a.accepted_unstable, 0);
  EXPECT_EQ(a.passed_stability_unstable, 0);
  EXPECT_EQ(a.count_mismatch, 0);
  // The audit is not vacuous: both outcomes occur and stable sets do get accepted.
  EXPECT_GT(a.truth_unstable, 30);
  EXPECT_GT(a.truth_stable, 30);
  EXPECT_GT(a.accepted, 10);
  // Step 5 is not a blanket refusal: on exact data it rejects few stable sets.
  EXPECT_LE(a.stability_rejected_stable, a.truth_stable / 20);
}

TEST(FilterStability, RandomAuditOnTheIdentifiedFrfAcceptsNoUnstableSet) {
  const Audit a = audit(identified_frf(), 100, 777);
  EXPECT_EQ(a.accepted_unstable, 0);
  EXPECT_EQ(a.passed_stability_unstable, 0);
  EXPECT_GT(a.truth_unstable, 10);
  EXPECT_GT(a.accepted, 3);
}

// One realization per axis: the response the check uses (axis_filter_response), the chain's state
// space (the model's part) and the twin's running sections (PeakFilterBank) are one filter.
TEST(FilterStability, TheCheckRealizesAnAxisAsTheTwinRunsIt) {
  const double Ts = model().control_period_s();
  AxisFiltersMsg axis;
  axis.filters = {PeakFilter{2 * M_PI * 6.5, 0.3, 0.01}, PeakFilter{2 * M_PI * 41.0, 0.05, 0.02}};
  twin::PeakFilterBank bank(Ts);
  for (std::size_t i = 0; i < axis.filters.size(); ++i) bank.set(2, i, axis.filters[i]);
  const twin::DiscreteStateSpace ss = twin::filter_chain_state_space(stage_sim::axis_filter_chain(axis, Ts), Ts);
  for (double f : log_frequency_grid_hz(0.5, 4000.0, 300)) {
    const cdouble F = stage_sim::axis_filter_response(axis, Ts, 2 * M_PI * f);
    const cdouble running = bank.frf(f)(2);
    EXPECT_LT(std::abs(F - running), 1e-9 * std::abs(running)) << f;
    EXPECT_LT(std::abs(twin::frequency_response(ss, 2 * M_PI * f)(0, 0) - F), 1e-7 * std::abs(F)) << f;
  }
  EXPECT_EQ(stage_sim::axis_filter_response(AxisFiltersMsg{}, Ts, 100.0), cdouble(1.0));
}
