// `designer serve`'s node logic on the in-memory bus (designer/node_designer.h): when it designs
// again (a running filter no longer matches the disturbance after a scan-velocity change; on
// request), and when it must not (the same disturbance under its own filter). Scans are simulated
// by the twin library itself (twin/closed_loop.h), so "filtered" scans are real closed-loop data.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <optional>
#include <thread>

#include "designer/node/node_designer.h"
#include "designer/node/design_request.h"
#include "idl/memory_bus.h"
#include "idl/scan_assembler.h"
#include "stage_sim/node/node_twin.h"
#include "twin/closed_loop.h"
#include "twin/controller.h"
#include "twin/identification.h"
#include "twin/scenario.h"

using namespace scantwin;
using namespace scantwin::net;
using namespace std::chrono_literals;

namespace {

// Plays the twin's part: publishes the FRF and scans (with whatever set it "runs").
struct FakeTwin {
  explicit FakeTwin(std::shared_ptr<MemoryDomain> d, twin::Scenario sc = twin::default_scenario())
      : bus(std::move(d)), base(std::move(sc)) {
    frf = bus.writer(topics::frf);
    errors = bus.writer(topics::errors);
    filters = bus.reader(topics::filters);
    status = bus.reader(topics::status);
    const twin::Scenario& s = base;
    const auto grid = log_frequency_grid_hz(1.0, 500.0, 1000);
    const PlantFrf p = twin::analytic_discrete_frf(s, grid);
    twin::DiagonalController c(s.controller);
    ControllerFrf cf;
    cf.freq_hz = grid;
    for (double f : grid) cf.C.push_back(c.discrete_frf(f));
    frf->write(to_message(p, cf, 1, false, "test"));
  }
  // One scan at `velocity` with `set` running (design id 0: none); beam_mode_N: the 7.5 Hz
  // coarse-stage line's force amplitude (absent: the default scenario's; 0 removes that line).
  void scan(double velocity, const FilterSetMsg* set, std::optional<double> beam_mode_N = std::nullopt) {
    twin::Scenario s = base;
    s.scan.velocity_m_s = velocity;
    if (beam_mode_N) s.disturbances.gravity_canceller.mode_force_amplitude_N = *beam_mode_N;
    s.seed += scan_id;
    twin::ScanSimOptions o;
    o.record_control = false;
    if (set != nullptr)
      for (int l = 0; l < kNumAxes; ++l)
        for (std::size_t i = 0; i < set->axes[l].filters.size(); ++i)
          o.peak_filters.push_back(twin::PeakFilterSetting{l, i, set->axes[l].filters[i]});
    if (set != nullptr)
      for (int l = 0; l < kNumAxes; ++l)
        if (set->axes[l].compensator) o.compensators.push_back(twin::LeadLagSetting{l, *set->axes[l].compensator});
    const auto res = twin::simulate_scan(s, o);
    for (const auto& c : split_into_chunks(res.errors, ++scan_id, set ? set->design_id : 0, 1000, seq)) errors->write(c);
  }
  std::vector<FilterSetMsg> take_sets() {
    std::vector<FilterSetMsg> out;
    FilterSetMsg f;
    while (filters->take(f)) out.push_back(f);
    return out;
  }
  std::string status_text(StatusEvent e) {
    std::string all;
    StatusMsg m;
    while (status->take(m))
      if (m.event == e) all += m.text + "\n";
    return all;
  }
  MemoryBus bus;
  twin::Scenario base;
  std::unique_ptr<Writer<FrequencyResponseMsg>> frf;
  std::unique_ptr<Writer<ErrorChunkMsg>> errors;
  std::unique_ptr<Reader<FilterSetMsg>> filters;
  std::unique_ptr<Reader<StatusMsg>> status;
  std::uint32_t scan_id = 0;
  std::uint64_t seq = 0;
};

void drain(designer::DesignerNode& n) {
  for (int i = 0; i < 5; ++i) n.step(1ms);
}

double hz(const FilterSetMsg& s) { return s.axes[0].filters.at(0).omega_rad_s / (2 * M_PI); }

designer::DesignerNodeOptions quiet() {
  designer::DesignerNodeOptions o;
  o.verbose = false;
  return o;
}

}  // namespace

TEST(DesignerNode, FollowsAVelocityChangeWhileItsFilterRunsAndIsQuietOtherwise) {
  auto domain = std::make_shared<MemoryDomain>();
  MemoryBus dbus(domain);
  designer::DesignerNode node(dbus, quiet());
  FakeTwin twin(domain);
  const double pitch = twin::default_scenario().disturbances.cogging.pitch_m;

  twin.scan(0.1, nullptr);  // scan 1: unfiltered, cogging at 6.54 Hz
  drain(node);
  auto sets = twin.take_sets();
  ASSERT_EQ(sets.size(), 1u);
  EXPECT_NEAR(hz(sets[0]), 0.1 / pitch, 0.01 * 0.1 / pitch);
  const FilterSetMsg set1 = sets[0];

  twin.scan(0.1, nullptr);  // the twin ran ahead: another unfiltered scan, same disturbance
  twin.scan(0.1, &set1);    // set 1 running, as predicted
  twin.scan(0.1, &set1);
  drain(node);
  EXPECT_TRUE(twin.take_sets().empty()) << twin.status_text(StatusEvent::design_published);

  twin.scan(0.13, &set1);  // scan 5: faster scan, line at 8.50 Hz, filter 1 mistuned
  drain(node);
  sets = twin.take_sets();
  ASSERT_EQ(sets.size(), 1u);
  EXPECT_EQ(sets[0].design_id, 2u);
  EXPECT_EQ(sets[0].based_on_scan, 5u);
  EXPECT_NEAR(hz(sets[0]), 0.13 / pitch, 0.01 * 0.13 / pitch);
  ASSERT_EQ(sets[0].axes[0].filters.size(), 1u);  // replaces set 1, does not add to it
  const std::string why = twin.status_text(StatusEvent::design_published);
  EXPECT_NE(why.find("removed by eq. 29"), std::string::npos) << why;

  twin.scan(0.13, &set1);  // set 2 not applied yet: not judged
  twin.scan(0.13, &sets[0]);
  twin.scan(0.13, &sets[0]);
  drain(node);
  EXPECT_TRUE(twin.take_sets().empty()) << twin.status_text(StatusEvent::design_published);
  EXPECT_EQ(node.designs().size(), 2u);
}

TEST(DesignerNode, DesignsOnRequestWithTheGivenFrequencyAndAnswersOnTheStatusTopic) {
  auto domain = std::make_shared<MemoryDomain>();
  MemoryBus dbus(domain), requester(domain);
  auto o = quiet();
  o.max_designs = 1;  // automatic designs stop after the first: the second can only come from the request
  designer::DesignerNode node(dbus, o);
  FakeTwin twin(domain);
  twin.scan(0.1, nullptr);
  drain(node);
  ASSERT_EQ(twin.take_sets().size(), 1u);

  std::thread t([&] { node.run(); });
  DesignRequestMsg rq;
  rq.request_id = 77;
  rq.requester = "test";
  rq.omega_rad_s = 2 * M_PI * 7.5;  // the coarse-stage beam mode instead of the cogging line
  rq.reason = "try the beam mode";
  const auto r = designer::request_design(requester, rq, 60s);
  DesignRequestMsg bad = rq;
  bad.request_id = 78;
  bad.axis = 9;
  const auto r_bad = designer::request_design(requester, bad, 10s);
  node.stop();
  t.join();

  ASSERT_EQ(r.kind, designer::RequestOutcome::Kind::published) << r.text;
  EXPECT_EQ(r.design_id, 2u);
  EXPECT_NE(r.text.find("request 77 from 'test' (try the beam mode)"), std::string::npos) << r.text;
  const auto sets = twin.take_sets();
  ASSERT_EQ(sets.size(), 1u);
  EXPECT_DOUBLE_EQ(sets[0].axes[0].filters.at(0).omega_rad_s, rq.omega_rad_s);
  EXPECT_EQ(sets[0].based_on_scan, 1u);  // the last complete scan it held
  EXPECT_EQ(r_bad.kind, designer::RequestOutcome::Kind::failed) << r_bad.text;
  EXPECT_NE(r_bad.text.find("ignored"), std::string::npos) << r_bad.text;
}

TEST(DesignerNode, ARequestWithoutADesignerSaysSo) {
  auto domain = std::make_shared<MemoryDomain>();
  MemoryBus requester(domain);
  DesignRequestMsg rq;
  rq.request_id = 1;
  rq.requester = "test";
  const auto t0 = std::chrono::steady_clock::now();
  const auto r = designer::request_design(requester, rq, 300ms);
  EXPECT_EQ(r.kind, designer::RequestOutcome::Kind::no_designer);
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 5s);
}

// A set with the largest id (4294967295) on the filters topic used to wrap the designer's counter
// to 0, the id the twin reserves for 'no filter': the twin then refused its own designer. The
// numbering restarts at 1 instead, and the real twin node accepts and applies that set.
TEST(DesignerNode, AfterTheLargestDesignIdItsNextSetIsAcceptedByTheTwin) {
  auto domain = std::make_shared<MemoryDomain>();
  MemoryBus dbus(domain), tbus(domain), hostile(domain);
  twin::Scenario s = twin::default_scenario();
  s.scan.region_duration_s = 1.0;
  s.scan.regions = 2;
  stage_sim::TwinNodeOptions to;
  to.scans = 1;
  to.repeat_disturbance = true;
  to.verbose = false;
  stage_sim::TwinNode twin_node(tbus, s, to);  // receives every set from now on
  designer::DesignerNode node(dbus, quiet());
  FakeTwin twin(domain);

  FilterSetMsg last;  // no filters: a plausible set the twin itself accepts
  last.design_id = std::numeric_limits<std::uint32_t>::max();
  last.designer = "someone";
  hostile.writer(topics::filters)->write(last);
  drain(node);
  EXPECT_EQ(node.last_design_id(), 4294967295u);

  twin.scan(0.1, nullptr);
  drain(node);
  auto sets = twin.take_sets();
  ASSERT_EQ(sets.size(), 2u);  // the hostile one, then the designer's
  EXPECT_EQ(sets[1].designer, quiet().process_name);
  EXPECT_EQ(sets[1].design_id, 1u) << "numbering restarts at 1 (0 is reserved)";

  // The twin node on the same FRF: the designer's set is accepted and runs in scan 1.
  const auto grid = log_frequency_grid_hz(1.0, 500.0, 1000);
  twin::DiagonalController c(s.controller);
  ControllerFrf cf;
  cf.freq_hz = grid;
  for (double f : grid) cf.C.push_back(c.discrete_frf(f));
  twin_node.set_frf(twin::analytic_discrete_frf(s, grid), cf, false);
  twin_node.run();
  EXPECT_EQ(twin_node.rejected_sets(), 0u);
  EXPECT_EQ(twin_node.accepted_sets(), 2u);
  ASSERT_EQ(twin_node.scans().size(), 1u);
  EXPECT_EQ(twin_node.scans()[0].design_id, 1u);
}

// Issue 18: a set that is not the designer's own runs on the twin (another participant's, here an
// EMPTY set that undoes the designer's filter): the designer no longer waits for its own set forever;
// it designs from the scan and supersedes the foreign set when its design does better by the redesign
// threshold, and says so. A foreign set as good as its own (the same filters under another id) is
// adopted, and it says that too.
TEST(DesignerNode, SupersedesAForeignSetThatDoesWorseAndAdoptsOneThatDoesAsWell) {
  auto domain = std::make_shared<MemoryDomain>();
  MemoryBus dbus(domain), other(domain);
  designer::DesignerNode node(dbus, quiet());
  FakeTwin twin(domain);
  auto foreign_writer = other.writer(topics::filters);
  twin.scan(0.1, nullptr);
  drain(node);
  auto sets = twin.take_sets();
  ASSERT_EQ(sets.size(), 1u);
  const FilterSetMsg ours = sets[0];
  twin.scan(0.1, &ours);  // ours runs
  drain(node);
  EXPECT_TRUE(twin.take_sets().empty());

  FilterSetMsg empty;  // undoes our filter
  empty.design_id = 40;
  empty.designer = "someone";
  foreign_writer->write(empty);
  drain(node);
  ASSERT_EQ(twin.take_sets().size(), 1u);  // the foreign set itself
  twin.scan(0.1, &empty);
  drain(node);
  sets = twin.take_sets();
  ASSERT_EQ(sets.size(), 1u) << "superseded: " << twin.status_text(StatusEvent::info);
  EXPECT_EQ(sets[0].design_id, 41u);
  EXPECT_EQ(sets[0].designer, quiet().process_name);
  EXPECT_EQ(sets[0].axes[0].filters.size(), 1u);
  const std::string published = twin.status_text(StatusEvent::design_published);
  EXPECT_NE(published.find("superseded the running filter set 40 from 'someone'"), std::string::npos) << published;

  twin.scan(0.1, &sets[0]);  // ours again
  FilterSetMsg copy = sets[0];  // the same filters under another id and name
  copy.design_id = 60;
  copy.designer = "someone";
  foreign_writer->write(copy);
  drain(node);
  twin.take_sets();
  twin.scan(0.1, &copy);
  twin.scan(0.1, &copy);
  drain(node);
  EXPECT_TRUE(twin.take_sets().empty()) << twin.status_text(StatusEvent::design_published);
  const std::string info = twin.status_text(StatusEvent::info);
  EXPECT_NE(info.find("adopted the running filter set 60 from 'someone' (not ours"), std::string::npos) << info;
  EXPECT_NE(info.find("not 20 % lower"), std::string::npos) << info;
  EXPECT_EQ(node.designs().size(), 2u);
}

namespace {
designer::DesignerNodeOptions cascade_options() {
  designer::DesignerNodeOptions o = quiet();
  o.design.cascade.filters = 2;  // design.yaml `filters: 2`
  // The default cascade_gone_fraction (3 %): a broad 15 Hz filter left without its line still takes
  // ~12 % off the sensor noise and ground floor there (measured in this test's scans), so it is the
  // spectral test (the measured amplitude at the filter fell below 1/3 of eq. 29's) that removes it.
  return o;
}
constexpr double kBeamHz = 15.0;  // the coarse-stage beam mode, moved away from the cogging line
bool has_filter_near(const FilterSetMsg& s, double f_hz) {
  for (const auto& p : s.axes[0].filters)
    if (std::abs(p.omega_rad_s / (2 * M_PI) - f_hz) < 0.05 * f_hz) return true;
  return false;
}
}  // namespace

std::string stage_names(const AxisFiltersMsg& a) {
  std::string s;
  for (const auto& st : a.alpha_stages) s += st.what + " (" + std::to_string(st.sections) + "); ";
  return s;
}
// `after` holds `before`'s stages and one more (its text containing `what`), with after's sections
// and alpha; the design's first stage is the paper's filter.
void expect_stages_extend(const AxisFiltersMsg& before, const AxisFiltersMsg& after, const std::string& what) {
  ASSERT_FALSE(before.alpha_stages.empty());
  EXPECT_EQ(before.alpha_stages.front().what, "single filter (paper)");
  ASSERT_EQ(after.alpha_stages.size(), before.alpha_stages.size() + 1) << stage_names(after);
  for (std::size_t k = 0; k < before.alpha_stages.size(); ++k) {
    EXPECT_EQ(after.alpha_stages[k].what, before.alpha_stages[k].what);
    EXPECT_EQ(after.alpha_stages[k].alpha, before.alpha_stages[k].alpha);
  }
  const auto& last = after.alpha_stages.back();
  EXPECT_NE(last.what.find(what), std::string::npos) << last.what;
  EXPECT_EQ(last.sections, after.filters.size() + (after.compensator ? 1 : 0));
  EXPECT_EQ(last.alpha, after.alpha);
  EXPECT_GT(last.alpha, 0.0);
}

// The well-damped loop of scenarios/robust_controller.yaml (DOB 6 Hz, lead 7.5 .. 120 Hz, PM 52 deg):
// room for a second filter (on the default loop, tuned onto the 4 dB / 20 deg circle, the first
// filter uses the phase margin up and a second one on top of it is sharper than the grid resolves).
twin::Scenario well_damped() {
  twin::Scenario s = twin::default_scenario();
  for (auto& a : s.controller.axis) {
    a.dob_cutoff_hz = 6.0;
    a.lead_zero_hz = 7.5;
    a.lead_pole_hz = 120.0;
  }
  return s;
}

// Issue 20: the running designer grows and shrinks a cascade. Scan 1 holds only the cogging line
// (6.54 Hz): one filter. The beam-mode line (moved to 15 Hz) appears: a second filter is designed with the
// first in the loop and the first is kept as it runs (no swap). The beam-mode line disappears: its
// filter is removed and the cogging filter stays.
TEST(DesignerNode, InCascadeModeANewLineGetsAFilterAndAFilterWhoseLineIsGoneIsRemoved) {
  auto domain = std::make_shared<MemoryDomain>();
  MemoryBus dbus(domain);
  designer::DesignerNode node(dbus, cascade_options());
  twin::Scenario sc = well_damped();
  sc.disturbances.gravity_canceller.mode_freq_hz = kBeamHz;
  for (auto& m : sc.disturbances.ground.floor_modes) m.force_rms_N = 0.0;  // no broad band near the line
  FakeTwin twin(domain, sc);
  const double cogging_hz = 0.1 / twin::default_scenario().disturbances.cogging.pitch_m;

  twin.scan(0.1, nullptr, 0.0);
  drain(node);
  auto sets = twin.take_sets();
  ASSERT_EQ(sets.size(), 1u);
  const FilterSetMsg first = sets[0];
  ASSERT_TRUE(has_filter_near(first, cogging_hz)) << twin.status_text(StatusEvent::design_published);
  EXPECT_FALSE(has_filter_near(first, kBeamHz));

  twin.scan(0.1, &first, 0.0);  // runs as predicted: quiet
  drain(node);
  EXPECT_TRUE(twin.take_sets().empty()) << twin.status_text(StatusEvent::design_published);

  const double beam_N = 1.0;  // a strong line: a dominant one in the error
  // The beam mode appears. Within three scans (each with the newest set, as the twin would run it)
  // the cascade covers both lines, and a filter was added with the running ones in the loop.
  FilterSetMsg grown = first;
  std::string why;
  for (int i = 0; i < 3 && !(has_filter_near(grown, kBeamHz) && has_filter_near(grown, cogging_hz)); ++i) {
    twin.scan(0.1, &grown, beam_N);
    drain(node);
    for (const auto& set : twin.take_sets()) grown = set;
    why += twin.status_text(StatusEvent::design_published);
  }
  ASSERT_TRUE(has_filter_near(grown, kBeamHz)) << why;
  ASSERT_TRUE(has_filter_near(grown, cogging_hz)) << why;
  // Grown, not designed again: the running peaks keep their frequencies exactly (no swap), one more.
  EXPECT_NE(why.find("added a peak at"), std::string::npos) << why;
  EXPECT_EQ(why.find("whole cascade designed again"), std::string::npos) << why;
  ASSERT_EQ(grown.axes[0].filters.size(), first.axes[0].filters.size() + 1) << why;
  for (std::size_t i = 0; i < first.axes[0].filters.size(); ++i)
    EXPECT_EQ(grown.axes[0].filters[i].omega_rad_s, first.axes[0].filters[i].omega_rad_s) << why;
  // alpha per stage on the wire: the design's stages, then the peak added on the twin with the grown
  // cascade's sections and alpha.
  expect_stages_extend(first.axes[0], grown.axes[0], "added for a new line");

  twin.scan(0.1, &grown, beam_N);
  twin.scan(0.1, &grown, beam_N);
  drain(node);
  EXPECT_TRUE(twin.take_sets().empty()) << "both lines persist: no swap " << twin.status_text(StatusEvent::design_published);

  twin.scan(0.1, &grown, 0.0);  // the beam mode is gone
  drain(node);
  sets = twin.take_sets();
  const std::size_t before = grown.axes[0].filters.size();
  ASSERT_EQ(sets.size(), 1u) << twin.status_text(StatusEvent::info);
  ASSERT_EQ(sets.size(), 1u) << twin.status_text(StatusEvent::info);
  const std::string why2 = twin.status_text(StatusEvent::design_published);
  EXPECT_FALSE(has_filter_near(sets[0], kBeamHz)) << why2;
  EXPECT_NE(why2.find("Hz is gone"), std::string::npos) << why2;
  EXPECT_NE(why2.find("removed the peak at 14.9"), std::string::npos) << why2;
  EXPECT_LE(sets[0].axes[0].filters.size(), before) << why2;
  // The cogging filter stays on its line: the whole cascade designed again from the errors with the
  // running set removed (eq. 29 under its gain cap, where the suppressed cogging line reads as a
  // hole) would move it off and is not taken.
  EXPECT_TRUE(has_filter_near(sets[0], cogging_hz)) << why2;
  // ... and the running peaks, narrowed for the growth, are back as the first set had them.
  EXPECT_TRUE(same_filters(sets[0], first, 1e-12)) << why2;
  EXPECT_NE(why2.find("the remaining peaks as in filter set " + std::to_string(first.design_id)), std::string::npos) << why2;
  EXPECT_EQ(stage_names(sets[0].axes[0]), stage_names(first.axes[0])) << "the history as set 1 had it";
  EXPECT_EQ(why2.find("whole cascade designed again"), std::string::npos) << why2;

  twin.scan(0.1, &sets[0], 0.0);  // the shrunk cascade runs as predicted: quiet (no swap back)
  twin.scan(0.1, &sets[0], 0.0);
  drain(node);
  EXPECT_TRUE(twin.take_sets().empty()) << twin.status_text(StatusEvent::design_published);
}

// design.yaml's running-designer keys (Options::running) reach the node's options; --axis wins.
TEST(DesignerNodeOptions, TakeTheDesignYamlRunningSettingsUnlessAFlagGaveTheAxes) {
  designer::DesignerNodeOptions o = quiet();
  o.design.running.axes = {0, 1};
  o.design.running.cascade_gone_fraction = 0.2;
  o.design.running.cascade_redesign_margin = 0.05;
  designer::DesignerNodeOptions from_yaml = o;
  from_yaml.take_running_settings(false);
  EXPECT_EQ(from_yaml.axes, (std::vector<int>{0, 1}));
  EXPECT_EQ(from_yaml.cascade_gone_fraction, 0.2);
  EXPECT_EQ(from_yaml.cascade_redesign_margin, 0.05);
  designer::DesignerNodeOptions flag = o;
  flag.axes = {3};
  flag.take_running_settings(true);
  EXPECT_EQ(flag.axes, (std::vector<int>{3}));
  EXPECT_EQ(flag.cascade_gone_fraction, 0.2);
  designer::DesignerNodeOptions bad = quiet();
  bad.cascade_gone_fraction = 1.0;
  EXPECT_THROW(bad.validate(), std::invalid_argument);
}

namespace {
bool has_filter_near(const AxisFiltersMsg& a, double f_hz) {
  for (const auto& p : a.filters)
    if (std::abs(p.omega_rad_s / (2 * M_PI) - f_hz) < 0.05 * f_hz) return true;
  return false;
}
// The same cascade on one axis, bit for bit.
bool same_axis(const AxisFiltersMsg& a, const AxisFiltersMsg& b) {
  FilterSetMsg x, y;
  x.axes[0] = a;
  y.axes[0] = b;
  return same_filters(x, y, 0.0);
}
}  // namespace

// Issue 20 on two designed axes (design.yaml `axes: [x, y]`, scenarios/cascade_x_and_y.yaml): every
// designed axis is watched. A line that appears on y only (the cross beam's mode, moved to 15 Hz and
// coupled to y alone) grows y's cascade by a peak designed with the running filters in the loop, and
// when it is gone that peak is removed; x's cascade stays exactly as it runs throughout, and y's
// running peaks keep their frequencies (no swap).
TEST(DesignerNode, OnTwoAxesALineAppearingAndVanishingOnYGrowsAndShrinksYsCascadeWhileXsStays) {
  auto domain = std::make_shared<MemoryDomain>();
  MemoryBus dbus(domain);
  designer::DesignerNodeOptions o = cascade_options();
  o.axes = {0, 1};
  designer::DesignerNode node(dbus, o);
  twin::Scenario sc = well_damped();
  sc.disturbances.gravity_canceller.mode_freq_hz = kBeamHz;
  sc.disturbances.gravity_canceller.mode_coupling << 0.0, 1.0, 0.0, 0.0, 0.0, 0.0;  // y only
  for (auto& m : sc.disturbances.ground.floor_modes) m.force_rms_N = 0.0;
  FakeTwin twin(domain, sc);
  const double cogging_hz = 0.1 / twin::default_scenario().disturbances.cogging.pitch_m;

  twin.scan(0.1, nullptr, 0.0);
  drain(node);
  auto sets = twin.take_sets();
  ASSERT_EQ(sets.size(), 1u) << twin.status_text(StatusEvent::design_failed);
  const FilterSetMsg first = sets[0];
  ASSERT_TRUE(has_filter_near(first.axes[0], cogging_hz)) << twin.status_text(StatusEvent::design_published);
  ASSERT_FALSE(first.axes[1].filters.empty()) << "y is designed too";
  EXPECT_FALSE(has_filter_near(first.axes[1], kBeamHz));
  EXPECT_FALSE(has_filter_near(first.axes[0], kBeamHz));

  twin.scan(0.1, &first, 0.0);  // runs as predicted on both axes: quiet
  drain(node);
  EXPECT_TRUE(twin.take_sets().empty()) << twin.status_text(StatusEvent::design_published);

  FilterSetMsg grown = first;
  std::string why;
  for (int i = 0; i < 3 && !has_filter_near(grown.axes[1], kBeamHz); ++i) {
    twin.scan(0.1, &grown, 1.0);  // the y line appears
    drain(node);
    for (const auto& set : twin.take_sets()) grown = set;
    why += twin.status_text(StatusEvent::design_published);
  }
  ASSERT_TRUE(has_filter_near(grown.axes[1], kBeamHz)) << why;
  EXPECT_NE(why.find(" y with filter set 1"), std::string::npos) << "y's RMS or line is the reason: " << why;
  EXPECT_NE(why.find("Hz on y, designed with the running filters in the loop"), std::string::npos) << why;
  EXPECT_NE(why.find("added a peak at"), std::string::npos) << why;
  EXPECT_EQ(why.find("whole cascade designed again"), std::string::npos) << why;
  EXPECT_TRUE(same_axis(grown.axes[0], first.axes[0]))
      << "x's cascade stays as it runs: " << why;
  EXPECT_FALSE(has_filter_near(grown.axes[0], kBeamHz)) << why;
  ASSERT_EQ(grown.axes[1].filters.size(), first.axes[1].filters.size() + 1) << why;
  for (std::size_t i = 0; i < first.axes[1].filters.size(); ++i)
    EXPECT_EQ(grown.axes[1].filters[i].omega_rad_s, first.axes[1].filters[i].omega_rad_s) << "no swap on y: " << why;
  expect_stages_extend(first.axes[1], grown.axes[1], "added for a new line");
  EXPECT_EQ(stage_names(grown.axes[0]), stage_names(first.axes[0]));

  twin.scan(0.1, &grown, 1.0);
  twin.scan(0.1, &grown, 1.0);
  drain(node);
  EXPECT_TRUE(twin.take_sets().empty()) << "both y lines persist: no swap " << twin.status_text(StatusEvent::design_published);

  twin.scan(0.1, &grown, 0.0);  // the y line is gone
  drain(node);
  sets = twin.take_sets();
  ASSERT_EQ(sets.size(), 1u) << twin.status_text(StatusEvent::info);
  const std::string why2 = twin.status_text(StatusEvent::design_published);
  EXPECT_FALSE(has_filter_near(sets[0].axes[1], kBeamHz)) << why2;
  EXPECT_NE(why2.find("the line of the y peak filter at"), std::string::npos) << why2;
  EXPECT_NE(why2.find("Hz on y"), std::string::npos) << why2;
  EXPECT_EQ(sets[0].axes[1].filters.size(), first.axes[1].filters.size()) << why2;
  expect_stages_extend(grown.axes[1], sets[0].axes[1], "removed (its line is gone");
  EXPECT_TRUE(same_axis(sets[0].axes[0], first.axes[0]))
      << "x's cascade stays as it runs: " << why2;
  EXPECT_TRUE(has_filter_near(sets[0].axes[0], cogging_hz)) << why2;

  twin.scan(0.1, &sets[0], 0.0);  // the shrunk set runs as predicted: quiet
  twin.scan(0.1, &sets[0], 0.0);
  drain(node);
  EXPECT_TRUE(twin.take_sets().empty()) << twin.status_text(StatusEvent::design_published);
}
