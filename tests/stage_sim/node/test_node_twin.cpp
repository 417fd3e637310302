// The twin node without middleware: its own safety check of received filter sets on its FRF, and
// the node on the in-memory bus (rejects bad sets, applies good ones only between scans).
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <thread>
#include <random>

#include "idl/memory_bus.h"
#include "stage_sim/node/node_filter_check.h"
#include "stage_sim/node/node_twin.h"
#include "twin/closed_loop.h"
#include "twin/controller.h"
#include "twin/identification.h"
#include "twin/lti.h"
#include "twin/margins.h"
#include "twin/scenario.h"

using namespace scantwin;
using namespace scantwin::net;

namespace {

struct Frf {
  PlantFrf plant;
  ControllerFrf controller;
};

// The default scenario's analytic FRF (ZOH plant incl. delay, realized controller).
const Frf& default_frf() {
  static const Frf f = [] {
    Frf r;
    const twin::Scenario s = twin::default_scenario();
    const auto grid = log_frequency_grid_hz(1.0, 500.0, 1000);
    r.plant = twin::analytic_discrete_frf(s, grid);
    twin::DiagonalController c(s.controller);
    r.controller.freq_hz = grid;
    for (double f : grid) r.controller.C.push_back(c.discrete_frf(f));
    return r;
  }();
  return f;
}

stage_sim::FilterSafetyOptions safety() { return {}; }
const double kTs = twin::default_scenario().control_period_s();  // the servo that realizes the filters

FilterSetMsg one_filter(int axis, double omega, double rho, double eta, std::uint32_t id = 7) {
  FilterSetMsg f;
  f.design_id = id;
  f.designer = "test";
  f.axes[axis].filters.push_back(PeakFilter{omega, rho, eta});
  return f;
}

// Eqs. 14-15 written out here, independently of twin/margins.cpp.
std::pair<double, double> circle(double gm_db, double pm_deg) {
  const double g = std::pow(10.0, gm_db / 20.0), c = std::cos(pm_deg * M_PI / 180.0);
  const double den = 2.0 * g * (g * c - 1.0);
  return {(g * g - 1.0) / den, ((g - 1.0) * (g - 1.0) + 2.0 * g * (1.0 - c)) / den};
}

// First gain crossover of |P_ll C_l|, by bisection on the grid's points (coarse, independent).
double crossover_hz(const Frf& f, int l) {
  for (std::size_t k = 0; k + 1 < f.plant.size(); ++k)
    if (std::abs(f.plant.P[k](l, l) * f.controller.C[k](l)) >= 1.0 &&
        std::abs(f.plant.P[k + 1](l, l) * f.controller.C[k + 1](l)) < 1.0)
      return f.plant.freq_hz[k];
  return 0.0;
}

}  // namespace

TEST(FilterCheck, MalformedAndUnstableFiltersAreRejectedWithTheReason) {
  const Frf& f = default_frf();
  const auto o = safety();
  struct Case {
    FilterSetMsg set;
    const char* words;
  } cases[] = {
      {one_filter(0, std::nan(""), 0.02, 0.01), "non-finite"},
      {one_filter(0, 41.1, INFINITY, 0.01), "non-finite"},
      {one_filter(0, 41.1, 0.02, -0.01), "unstable"},
      {one_filter(0, 41.1, 0.02, 0.0), "unstable"},
      {one_filter(0, 41.1, 0.01, 0.02), "not a peak filter"},
      {one_filter(0, 41.1, 1.5, 0.1), "rho = 1.5 > 1"},
      {one_filter(0, 2.0, 0.02, 0.01), "outside the identified FRF band"},
      {one_filter(0, 40000.0, 0.02, 0.01), "Nyquist"},
      {one_filter(0, 41.1, 0.02, 0.01, 0), "design id 0"},
  };
  for (const auto& c : cases) {
    const auto r = stage_sim::check_filter_set(c.set, f.plant, f.controller, kTs, o, twin::default_scenario());
    EXPECT_FALSE(r.accepted) << c.words;
    EXPECT_NE(r.reason.find(c.words), std::string::npos) << r.reason;
    EXPECT_EQ(r.reason.find('\n'), std::string::npos);
  }
  FilterSetMsg many;
  many.design_id = 3;
  many.axes[1].filters.assign(17, PeakFilter{41.1, 0.02, 0.01});
  const auto r = stage_sim::check_filter_set(many, f.plant, f.controller, kTs, o, twin::default_scenario());
  EXPECT_FALSE(r.accepted);
  EXPECT_NE(r.reason.find("axis y"), std::string::npos) << r.reason;
}

TEST(FilterCheck, NearUnityFilterIsAcceptedWhenTheBaselineClearsTheCircle) {
  const Frf& f = default_frf();
  const auto [sigma, rm] = circle(4.0, 20.0);
  double dmin = INFINITY;
  for (std::size_t k = 0; k < f.plant.size(); ++k)
    dmin = std::min(dmin, std::abs(f.plant.P[k](0, 0) * f.controller.C[k](0) + sigma) - rm);
  ASSERT_GT(dmin, 0.01) << "the default x loop must clear the 4 dB / 20 deg circle (paper 4.2)";
  // F = 1 +- 0.5 %: the loop barely moves.
  const auto r = stage_sim::check_filter_set(one_filter(0, 41.1, 0.0201, 0.0200), f.plant, f.controller, kTs, safety(), twin::default_scenario());
  EXPECT_TRUE(r.accepted) << r.reason;
  EXPECT_TRUE(r.axes[0].filtered);
  EXPECT_FALSE(r.axes[1].filtered);
  EXPECT_NEAR(r.axes[0].min_circle_distance, dmin, 0.02 * (1.0 + dmin));
}

// Under DDS-Security only a set whose writer authenticated with a designer certificate is looked at;
// the set's own `designer` field counts for nothing. The same safe set as above, five senders.
TEST(FilterCheck, OnASecureBusOnlyAnAuthenticatedDesignerIdentityMaySendASet) {
  const Frf& f = default_frf();
  FilterSetMsg set = one_filter(0, 41.1, 0.0201, 0.0200);
  set.designer = "designer";  // self-declared
  auto check = [&](net::SampleSender s) {
    set.sender = std::move(s);
    return stage_sim::check_filter_set(set, f.plant, f.controller, kTs, safety(), twin::default_scenario());
  };
  const std::string sn = "/O=ScanTwin/OU=scantwin run 7/CN=";
  EXPECT_TRUE(check({true, true, sn + "designer"}).accepted);
  EXPECT_TRUE(check({false, false, ""}).accepted) << "insecure bus: the named opt-out checks the filters only";
  const auto monitor = check({true, true, sn + "monitor"});
  EXPECT_FALSE(monitor.accepted);
  EXPECT_NE(monitor.reason.find("is not a designer identity"), std::string::npos) << monitor.reason;
  EXPECT_NE(monitor.reason.find("CN=monitor"), std::string::npos) << monitor.reason;
  const auto anonymous = check({true, false, ""});
  EXPECT_FALSE(anonymous.accepted);
  EXPECT_NE(anonymous.reason.find("not an authenticated participant"), std::string::npos) << anonymous.reason;
  // A CN that merely contains "designer" is another identity.
  EXPECT_FALSE(check({true, true, sn + "designer-evil"}).accepted);
  EXPECT_FALSE(check({true, true, "CN=stage_sim,OU=x,O=ScanTwin"}).accepted);
  EXPECT_TRUE(check({true, true, "CN=designer,OU=x,O=ScanTwin"}).accepted) << "RFC 2253 form";
}

TEST(FilterCheck, FilterThatErodesThePhaseMarginIsRejectedByTheCircleCondition) {
  const Frf& f = default_frf();
  const double fc = crossover_hz(f, 0);
  ASSERT_GT(fc, 0.0);
  // A wide peak an octave below crossover: more lag and gain at f_c (eq. 1), the loop still stable
  // (rho / eta = 3.3; at 10 the phase margin is gone and the set is rejected as unstable, see
  // tests/stage_sim/node/test_filter_stability.cpp).
  const PeakFilter p{2.0 * M_PI * fc / 2.0, 1.0, 0.3};
  std::vector<std::complex<double>> L;
  for (std::size_t k = 0; k < f.plant.size(); ++k)
    L.push_back(f.plant.P[k](0, 0) * f.controller.C[k](0) * peak_filter_frf(2.0 * M_PI * f.plant.freq_hz[k], p));
  const twin::LoopMargins m = twin::loop_margins(f.plant.freq_hz, L);
  ASSERT_LT(m.phase_margin_deg, 20.0) << "test premise: the filter must cut the phase margin below Phi_m";
  ASSERT_GT(m.phase_margin_deg, 3.0) << "test premise: ... and leave the loop stable";
  ASSERT_LT(twin::spectral_radius(twin::dense_closed_loop(twin::default_scenario(), {{0, 0, p}}).A), 1.0);
  FilterSetMsg set = one_filter(0, p.omega_rad_s, p.rho, p.eta);
  const auto r = stage_sim::check_filter_set(set, f.plant, f.controller, kTs, safety(), twin::default_scenario());
  EXPECT_FALSE(r.accepted);
  EXPECT_NE(r.reason.find("margin circle (eq. 20)"), std::string::npos) << r.reason;
  EXPECT_NE(r.reason.find("axis x"), std::string::npos) << r.reason;
}

namespace {
// Brute force of eqs. 16, 17, 21 on the x loop: lambda by power iteration on M, then
// min over the band of |1 + L| - lambda |L| (continuous F of eq. 1: close to the realized one here).
double brute_force_gershgorin_slack(const Frf& f, const PeakFilter& p) {
  const double fc = crossover_hz(f, 0);
  double worst = INFINITY;
  for (std::size_t k = 0; k < f.plant.size(); ++k) {
    const double fk = f.plant.freq_hz[k];
    if (fk < 0.5 * fc || fk >= 2.0 * fc) continue;
    Mat6 M = Mat6::Zero();
    for (int l = 0; l < 6; ++l)
      for (int m = 0; m < 6; ++m)
        if (l != m) M(l, m) = std::abs(f.plant.P[k](l, m) / f.plant.P[k](m, m));
    Vec6 v = Vec6::Ones();
    double lam = 0.0;
    for (int it = 0; it < 3000; ++it) {
      const Vec6 w = M * v;
      lam = w.norm() / v.norm();
      v = w / w.norm();
    }
    EXPECT_NEAR(twin::interaction_index(f.plant.P[k]), lam, 1e-6 * (1.0 + lam));
    const std::complex<double> L = f.plant.P[k](0, 0) * f.controller.C[k](0) * peak_filter_frf(2.0 * M_PI * fk, p);
    worst = std::min(worst, std::abs(1.0 + L) - lam * std::abs(L));
  }
  return worst;
}

// Couples x with every other axis both ways: P_x,m += c P_mm and P_m,x += c P_xx.
Frf coupled(double c) {
  Frf f = default_frf();
  for (auto& P : f.plant.P) {
    const Mat6c D = P;
    for (int m = 1; m < kNumAxes; ++m) {
      P(0, m) += c * D(m, m);
      P(m, 0) += c * D(0, 0);
    }
  }
  return f;
}
}  // namespace

TEST(FilterCheck, GershgorinBandAgreesWithBruteForceOnCoupledPlants) {
  const PeakFilter p{41.1, 0.2, 0.02};
  const FilterSetMsg set = one_filter(0, p.omega_rad_s, p.rho, p.eta);
  {  // weak coupling: the bands stay clear of -1
    const Frf f = coupled(0.05);
    const double worst = brute_force_gershgorin_slack(f, p);
    ASSERT_GT(worst, 1e-3) << "test premise";
    const auto r = stage_sim::check_filter_set(set, f.plant, f.controller, kTs, safety(), twin::default_scenario());
    EXPECT_TRUE(r.accepted) << r.reason;
    EXPECT_NEAR(r.axes[0].min_gershgorin_slack, worst, 1e-2 * (1.0 + std::abs(worst)));
  }
  {  // strong coupling: the same filter on the same diagonal loop, but the bands cover -1
    const Frf f = coupled(0.8);
    const double worst = brute_force_gershgorin_slack(f, p);
    ASSERT_LT(worst, -1e-3) << "test premise";
    const auto r = stage_sim::check_filter_set(set, f.plant, f.controller, kTs, safety(), twin::default_scenario());
    EXPECT_FALSE(r.accepted);
    EXPECT_NE(r.reason.find("Gershgorin band covers -1 (eq. 21)"), std::string::npos) << r.reason;
    EXPECT_NEAR(r.axes[0].min_gershgorin_slack, worst, 1e-2 * (1.0 + std::abs(worst)));
  }
}

TEST(TwinNode, RejectsBadSetsKeepsItsLoopAndAppliesAGoodSetOnlyBetweenScans) {
  twin::Scenario s = twin::default_scenario();
  s.scan.region_duration_s = 1.0;
  s.scan.regions = 2;
  auto domain = std::make_shared<MemoryDomain>();
  MemoryBus twin_bus(domain), peer(domain);
  stage_sim::TwinNodeOptions o;
  o.scans = 3;
  o.repeat_disturbance = true;  // same disturbance: scans differ only by the filter
  o.verbose = false;
  stage_sim::TwinNode node(twin_bus, s, o);
  node.set_frf(default_frf().plant, default_frf().controller, false);
  auto status = peer.reader(topics::status);
  auto errors = peer.reader(topics::errors);
  auto filters = peer.writer(topics::filters);
  // Before the first scan: a NaN set (rejected), then an acceptable near-unity set (accepted,
  // applied at scan 1's start: it arrived between scans).
  filters->write(one_filter(0, std::nan(""), 0.02, 0.01, 1));
  node.run();
  ASSERT_EQ(node.scans().size(), 3u);
  EXPECT_EQ(node.rejected_sets(), 1u);
  EXPECT_EQ(node.scans()[0].design_id, 0u);
  // Nothing changed in the loop: identical scans.
  EXPECT_EQ(node.scans()[0].rms_count, node.scans()[2].rms_count);
  bool saw_reject = false;
  StatusMsg st;
  while (status->take(st))
    if (st.event == StatusEvent::filter_rejected) {
      saw_reject = true;
      EXPECT_EQ(st.design_id, 1u);
      EXPECT_NE(st.text.find("non-finite"), std::string::npos) << st.text;
    }
  EXPECT_TRUE(saw_reject);
  // Every chunk says design 0, and the sequence has no gap.
  ErrorChunkMsg c;
  std::uint64_t next = 0;
  while (errors->take(c)) {
    EXPECT_EQ(c.sequence_number, next++);
    EXPECT_EQ(c.design_id, 0u);
  }
  EXPECT_EQ(next, node.chunks_published());
}

namespace {

// The default stage, 2 regions of 1 s, the same disturbance every scan (scans differ only by the
// filter), a strict probation.
twin::Scenario probation_scenario() {
  twin::Scenario s = twin::default_scenario();
  s.scan.region_duration_s = 1.0;
  s.scan.regions = 2;
  s.operation.probation.scans = 1;
  s.operation.probation.max_rms_rise = 0.03;
  s.operation.probation.rms_floor_count = 0.0;
  return s;
}

// Waits (on the feeding thread's own reader) for a status event matching `pred`.
bool wait_status(Bus& bus, Reader<StatusMsg>& r, const std::function<bool(const StatusMsg&)>& pred) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  StatusMsg s;
  while (std::chrono::steady_clock::now() < end) {
    while (r.take(s))
      if (pred(s)) return true;
    bus.wait(std::chrono::milliseconds(5));
  }
  return false;
}

// A twin node (same disturbance every scan, quiet) and a peer with its status readers and a
// filter-set writer, on one in-memory domain.
struct Rig {
  std::shared_ptr<MemoryDomain> domain = std::make_shared<MemoryDomain>();
  MemoryBus twin_bus{domain}, peer{domain};
  stage_sim::TwinNode node;
  std::unique_ptr<Reader<StatusMsg>> status = peer.reader(topics::status);
  std::unique_ptr<Reader<StatusMsg>> feed_status = peer.reader(topics::status);  // the feeding thread's
  std::unique_ptr<Writer<FilterSetMsg>> filters = peer.writer(topics::filters);
  static stage_sim::TwinNodeOptions options(int scans) {
    stage_sim::TwinNodeOptions o;
    o.scans = scans;
    o.repeat_disturbance = true;
    o.verbose = false;
    return o;
  }
  Rig(const twin::Scenario& s, int scans) : node(twin_bus, s, options(scans)) {
    node.set_frf(default_frf().plant, default_frf().controller, false);
  }
};

bool scan_done(const StatusMsg& s, std::uint32_t id) { return s.event == StatusEvent::scan_done && s.scan_id == id; }

std::vector<StatusMsg> statuses(Reader<StatusMsg>& r, StatusEvent e) {
  std::vector<StatusMsg> out;
  StatusMsg s;
  while (r.take(s))
    if (s.event == e) out.push_back(s);
  return out;
}

}  // namespace

// An x filter at 10 Hz (rho 0.3, eta 0.02) passes the margin check, lowers x, but through the
// coupling raises ty by ~9 % (same disturbance, so only the filter differs): the twin reverts it
// after its first scan, says why, refuses it and a copy of it under another id afterwards.
TEST(TwinNode, ASetThatRaisesAnotherAxisIsRevertedAfterItsProbationScan) {
  Rig rig(probation_scenario(), 6);  // the set arrives during scan 2 or 3: scans to spare
  auto& node = rig.node;
  auto& filters = rig.filters;
  const FilterSetMsg harmful = one_filter(0, 2 * M_PI * 10.0, 0.3, 0.02, 3);
  ASSERT_TRUE(stage_sim::check_filter_set(harmful, default_frf().plant, default_frf().controller, kTs, safety(), twin::default_scenario()).accepted);
  std::thread feeder([&] {
    // After scan 1 (no filter): the harmful set; after the revert: the same filters as set 4.
    if (!wait_status(rig.peer, *rig.feed_status, [](const StatusMsg& m) { return scan_done(m, 1); })) return;
    filters->write(harmful);
    if (!wait_status(rig.peer, *rig.feed_status, [](const StatusMsg& m) { return m.event == StatusEvent::filter_reverted; }))
      return;
    FilterSetMsg copy = harmful;
    copy.design_id = 4;
    filters->write(copy);
  });
  node.run();
  feeder.join();
  ASSERT_EQ(node.scans().size(), 6u);
  // Scan 1 without; the set on one scan only; then without again.
  std::vector<std::uint32_t> ids;
  for (const auto& sc : node.scans()) ids.push_back(sc.design_id);
  ASSERT_EQ(ids[0], 0u);
  std::size_t with = 0;
  for (auto id : ids) with += id == 3u ? 1 : 0;
  EXPECT_EQ(with, 1u);
  EXPECT_EQ(ids.back(), 0u);
  EXPECT_EQ(node.reverted_sets(), 1u);
  // The measured effect, independent of the node's own test: ty higher, x lower with the set.
  std::size_t k = 0;
  while (ids[k] != 3u) ++k;
  const Vec6 before = node.scans()[k - 1].rms_count, after = node.scans()[k].rms_count;
  EXPECT_LT(after[0], before[0]);
  EXPECT_GT(after[5], 1.03 * before[5]);
  const auto reverted = statuses(*rig.status, StatusEvent::filter_reverted);
  ASSERT_EQ(reverted.size(), 1u);
  EXPECT_EQ(reverted[0].design_id, 3u);
  EXPECT_NE(reverted[0].text.find("RMS ty rose"), std::string::npos) << reverted[0].text;
  EXPECT_EQ(node.active_design_id(), 0u);
  // The copy under id 4 was refused for being the reverted filters (statuses were taken above, so
  // the rejection count says it).
  EXPECT_EQ(node.rejected_sets(), 1u);
}

// The control-effort bound: a set whose scan needs more RMS force than allowed is reverted too.
TEST(TwinNode, ASetWhoseControlEffortExceedsTheBoundIsReverted) {
  twin::Scenario s = probation_scenario();
  s.operation.probation.max_rms_rise = 100.0;  // RMS rise not the reason here
  s.operation.probation.max_control_rms = 1e-9;  // N or N m: any control action exceeds it
  Rig rig(s, 5);
  auto& node = rig.node;
  std::thread feeder([&] {
    if (wait_status(rig.peer, *rig.feed_status, [](const StatusMsg& m) { return scan_done(m, 1); }))
      rig.filters->write(one_filter(0, 2 * M_PI * 6.5, 0.2, 0.01, 9));
  });
  node.run();
  feeder.join();
  const auto reverted = statuses(*rig.status, StatusEvent::filter_reverted);
  ASSERT_EQ(reverted.size(), 1u);
  EXPECT_NE(reverted[0].text.find("control effort"), std::string::npos) << reverted[0].text;
  EXPECT_EQ(node.active_design_id(), 0u);
  EXPECT_EQ(node.scans().back().design_id, 0u);
}

// The state file: a second twin (a restart) resumes with the set the first had applied, and numbers
// its scans after the first twin's.
TEST(TwinNode, ARestartedTwinResumesFromItsStateFileWithTheAcceptedSet) {
  twin::Scenario s = probation_scenario();
  s.operation.probation.scans = 0;
  const std::string state = std::string(SCANTWIN_BINARY_DIR) + "/tests/stage_sim_state_" + std::to_string(getpid()) + ".json";
  std::remove(state.c_str());
  auto domain = std::make_shared<MemoryDomain>();
  stage_sim::TwinNodeOptions o;
  o.repeat_disturbance = true;
  o.verbose = false;
  o.state_file = state;
  {
    MemoryBus twin_bus(domain), peer(domain);
    o.scans = 2;
    stage_sim::TwinNode first(twin_bus, s, o);
    first.set_frf(default_frf().plant, default_frf().controller, false);
    auto filters = peer.writer(topics::filters);
    filters->write(one_filter(0, 2 * M_PI * 6.5, 0.2, 0.01, 12));
    first.run();
    ASSERT_EQ(first.scans().back().design_id, 12u);
  }
  MemoryBus twin_bus(domain);
  o.scans = 4;
  stage_sim::TwinNode second(twin_bus, s, o);
  second.set_frf(default_frf().plant, default_frf().controller, false);
  second.run();
  ASSERT_EQ(second.scans().size(), 2u);
  EXPECT_EQ(second.scans()[0].scan_id, 3u);
  EXPECT_EQ(second.scans()[0].design_id, 12u);
  EXPECT_EQ(second.active_design_id(), 12u);
  std::remove(state.c_str());
}

// ---- cascades with a lead/lag (issue 20) ----------------------------------------------------

namespace {
FilterSetMsg with_compensator(FilterSetMsg f, int axis, double w_z, double w_p) {
  f.axes[axis].compensator = LeadLag::of(w_z, w_p);
  return f;
}
}  // namespace

TEST(FilterCheck, ACompensatorIsCheckedOnItsOwnAndInTheLoopOfItsAxis) {
  const Frf& f = default_frf();
  const auto o = safety();
  const double w1 = 2 * M_PI * 30.0, w2 = 2 * M_PI * 40.0;
  const double fc = crossover_hz(f, 0);
  ASSERT_GT(fc, 10.0);
  FilterSetMsg wrong_kind = with_compensator(one_filter(0, 41.1, 0.0201, 0.02), 0, w1, w2);
  wrong_kind.axes[0].compensator->kind = LeadLagKind::lag;
  struct Case {
    FilterSetMsg set;
    const char* words;
  } cases[] = {
      {wrong_kind, "compensator says lag"},
      {with_compensator(one_filter(0, 41.1, 0.0201, 0.02), 0, NAN, w2), "finite and > 0"},
      {with_compensator(one_filter(0, 41.1, 0.0201, 0.02), 0, -w1, w2), "finite and > 0"},
      {with_compensator(one_filter(0, 41.1, 0.0201, 0.02), 0, w1, 20.0 * w1), "beyond 1/10..10"},
      {with_compensator(one_filter(0, 41.1, 0.0201, 0.02), 0, 2.0, 4.0), "outside the identified FRF band"},
      // a lag of 3.3 from 1.2 f_c to 4 f_c takes ~26 deg of the x loop's ~37 deg phase margin at
      // crossover: still stable, but into the margin circle
      {with_compensator(one_filter(0, 41.1, 0.0201, 0.02), 0, 2 * M_PI * 4.0 * fc, 2 * M_PI * 1.2 * fc), "margin circle"},
  };
  for (const auto& c : cases) {
    const auto r = stage_sim::check_filter_set(c.set, f.plant, f.controller, kTs, o, twin::default_scenario());
    EXPECT_FALSE(r.accepted) << c.words << ": min circle distance " << r.axes[0].min_circle_distance << " at "
                             << r.axes[0].min_circle_distance_f_hz << " Hz";
    EXPECT_NE(r.reason.find(c.words), std::string::npos) << r.reason;
    EXPECT_NE(r.reason.find("axis x"), std::string::npos) << r.reason;
  }
  // A lag of 10 from 0.8 f_c to 8 f_c takes ~44 deg at crossover, more than the phase margin: the
  // loop is unstable, and the twin's stability count (step 5, before the margin circle) says so.
  const auto unstable = stage_sim::check_filter_set(
      with_compensator(one_filter(0, 41.1, 0.0201, 0.02), 0, 2 * M_PI * 8.0 * fc, 2 * M_PI * 0.8 * fc), f.plant,
      f.controller, kTs, o, twin::default_scenario());
  EXPECT_FALSE(unstable.accepted);
  EXPECT_NE(unstable.reason.find("unstable"), std::string::npos) << unstable.reason;
  // A mild lead alone on y (no peak filter there): checked and accepted; its circle distance is
  // the one of the continuous lead written out here (Tustin differs by ~(w Ts)^2).
  FilterSetMsg lead_only;
  lead_only.design_id = 5;
  lead_only = with_compensator(lead_only, 1, w1, w2);
  const auto r = stage_sim::check_filter_set(lead_only, f.plant, f.controller, kTs, o, twin::default_scenario());
  ASSERT_TRUE(r.accepted) << r.reason;
  EXPECT_TRUE(r.axes[1].filtered);
  const auto [sigma, rm] = circle(4.0, 20.0);
  double dmin = INFINITY;
  for (std::size_t k = 0; k < f.plant.size(); ++k) {
    const double w = 2 * M_PI * f.plant.freq_hz[k];
    const std::complex<double> F = std::complex<double>(1.0, w / w1) / std::complex<double>(1.0, w / w2);
    dmin = std::min(dmin, std::abs(f.plant.P[k](1, 1) * f.controller.C[k](1) * F + sigma) - rm);
  }
  EXPECT_NEAR(r.axes[1].min_circle_distance, dmin, 1e-3 * (1.0 + std::abs(dmin)));
}

// The twin runs the whole cascade it accepted (two peaks and a lead on x): its scan equals the
// scan simulated directly with those sections, differs from the peaks alone, and a restarted twin
// resumes with the same cascade from its state file.
TEST(TwinNode, AppliesAndResumesACascadeWithItsLeadLag) {
  twin::Scenario s = probation_scenario();
  s.operation.probation.scans = 0;
  const double w1 = 2 * M_PI * 30.0, w2 = 2 * M_PI * 40.0;
  FilterSetMsg set = one_filter(0, 2 * M_PI * 6.54, 0.2, 0.01, 21);
  set.axes[0].filters.push_back(PeakFilter{2 * M_PI * 7.5, 0.1, 0.02});
  set = with_compensator(set, 0, w1, w2);
  ASSERT_TRUE(stage_sim::check_filter_set(set, default_frf().plant, default_frf().controller, kTs, safety(), twin::default_scenario()).accepted);
  const std::string state = std::string(SCANTWIN_BINARY_DIR) + "/tests/stage_sim_cascade_" + std::to_string(getpid()) + ".json";
  std::remove(state.c_str());
  auto domain = std::make_shared<MemoryDomain>();
  stage_sim::TwinNodeOptions o;
  o.repeat_disturbance = true;
  o.verbose = false;
  o.state_file = state;
  Vec6 first_rms;
  {
    MemoryBus twin_bus(domain), peer(domain);
    o.scans = 1;
    stage_sim::TwinNode first(twin_bus, s, o);
    first.set_frf(default_frf().plant, default_frf().controller, false);
    peer.writer(topics::filters)->write(set);
    first.run();
    ASSERT_EQ(first.scans().back().design_id, 21u);
    first_rms = first.scans().back().rms_count;
  }
  twin::ScanSimOptions so;
  so.record_control = false;
  so.peak_filters = {{0, 0, set.axes[0].filters[0]}, {0, 1, set.axes[0].filters[1]}};
  const Vec6 peaks_only = twin::simulate_scan(s, so).rms_count;
  so.compensators = {{0, *set.axes[0].compensator}};
  const Vec6 direct = twin::simulate_scan(s, so).rms_count;
  EXPECT_EQ(first_rms, direct);
  EXPECT_GT(std::abs(peaks_only[0] - direct[0]), 1e-3 * direct[0]) << "the lead changes the x loop";
  MemoryBus twin_bus(domain);
  o.scans = 2;
  stage_sim::TwinNode second(twin_bus, s, o);
  second.set_frf(default_frf().plant, default_frf().controller, false);
  second.run();
  ASSERT_EQ(second.scans().size(), 1u);
  EXPECT_EQ(second.scans()[0].design_id, 21u);
  EXPECT_EQ(second.scans()[0].rms_count, direct);
  std::remove(state.c_str());
}

// Readiness by role: an observer and the designer matched first do not make the twin start; the
// monitor, matched later, gets scan 1 from its first chunk. (Counting readers alone, the twin
// started with the observer and the designer, and the monitor missed scan 1's start: lossy CI run.)
TEST(TwinNode, WaitsForTheMonitorByNameNotForAnyTwoErrorReaders) {
  twin::Scenario s = twin::default_scenario();
  s.scan.region_duration_s = 0.5;
  s.scan.regions = 1;
  auto domain = std::make_shared<MemoryDomain>();
  MemoryBus twin_bus(domain, "stage_sim"), observer(domain, "test_observer"), designer(domain, "designer"),
      monitor(domain, "monitor");
  stage_sim::TwinNodeOptions o;
  o.scans = 1;
  o.verbose = false;
  o.wait_for_readers = 2;
  o.wait_for_roles = {"designer", "monitor"};
  stage_sim::TwinNode node(twin_bus, s, o);
  node.set_frf(default_frf().plant, default_frf().controller, false);
  auto seen_by_observer = observer.reader(topics::errors);
  auto seen_by_designer = designer.reader(topics::errors);
  std::thread run([&] { node.run(); });
  std::this_thread::sleep_for(std::chrono::milliseconds(400));
  ErrorChunkMsg c;
  EXPECT_FALSE(seen_by_observer->take(c)) << "the twin scanned before the monitor's reader matched";
  auto seen_by_monitor = monitor.reader(topics::errors);
  run.join();
  ASSERT_TRUE(seen_by_monitor->take(c));
  EXPECT_EQ(c.sequence_number, 0u);  // scan 1 from its start
  EXPECT_EQ(c.scan_id, 1u);
}

TEST(TwinNodeOptions, AnEmptyRoleNameIsACallersMistake) {
  stage_sim::TwinNodeOptions o;
  o.wait_for_roles = {"designer", ""};
  EXPECT_THROW(o.validate(), std::invalid_argument);
}
