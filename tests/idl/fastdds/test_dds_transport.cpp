// Real Fast DDS tests of the message bus (idl/fastdds_bus.cpp) with the shipped profile:
// two processes, no lost error chunks at full speed, late joiners, liveliness, locality.
#include <gtest/gtest.h>

#include <dirent.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <set>
#include <sstream>

#include "idl/fastdds/fastdds_bus.h"
#include "tests/idl/fastdds/dds_test_util.h"

using namespace scantwin::net;
using namespace scantwin::net::testing;
using namespace std::chrono_literals;

namespace {

std::string test_name() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  return std::string(info->test_suite_name()) + "." + info->name();
}

std::unique_ptr<Bus> make_bus(int domain, const std::string& profile = "scantwin_participant",
                              const std::string& name = "test_dds") {
  FastDdsBusOptions o;
  o.domain_id = domain;
  o.participant_profile = profile;
  o.participant_name = name;
  return make_fastdds_bus(o);
}

// Receives error chunks until `count` arrived or timeout; checks order and every value.
void expect_lossless_stream(const std::string& profile, std::uint64_t count, std::size_t samples) {
  const int domain = private_domain_id(test_name());
  auto bus = make_bus(domain, profile);
  auto reader = bus->reader(topics::errors);
  std::vector<std::string> args = {SCANTWIN_DDS_PEER, "errors", "--domain", std::to_string(domain),
                                   "--count", std::to_string(count), "--samples", std::to_string(samples)};
  if (profile == "scantwin_participant_shm") args.push_back("--shm");
  const pid_t peer = spawn(args);
  ASSERT_GT(peer, 0);

  std::uint64_t expected = 0, gaps = 0, bad_values = 0;
  const auto t0 = std::chrono::steady_clock::now();
  std::chrono::steady_clock::time_point first{};
  const auto deadline = t0 + 90s;
  ErrorChunkMsg c;
  while (expected < count && std::chrono::steady_clock::now() < deadline) {
    if (!reader->take(c)) {
      bus->wait(100ms);
      continue;
    }
    if (expected == 0) first = std::chrono::steady_clock::now();
    if (c.sequence_number != expected) ++gaps;
    expected = c.sequence_number + 1;
    if (c.num_samples() != samples) ++bad_values;
    for (std::size_t i = 0; i < c.num_samples(); ++i)
      for (int a = 0; a < scantwin::kNumAxes; ++a)
        if (c.samples[scantwin::kNumAxes * i + a] != chunk_value(c.sequence_number, i, a)) ++bad_values;
  }
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - first).count();
  EXPECT_EQ(expected, count) << "stream did not complete within 90 s";
  EXPECT_EQ(gaps, 0u) << "sequence gaps (lost or reordered chunks)";
  EXPECT_EQ(bad_values, 0u);
  EXPECT_EQ(reader->lost_samples(), 0u);
  EXPECT_EQ(wait_exit(peer, 30s), 0) << "peer did not finish cleanly";
  reap(peer);
  c = ErrorChunkMsg{};
  EXPECT_FALSE(reader->take(c)) << "more chunks than published";
  std::printf("[ info ] %s: %llu chunks of %zu samples in %.2f s = %.0f chunks/s\n", profile.c_str(),
              static_cast<unsigned long long>(count), samples, secs, count / std::max(secs, 1e-9));
}

}  // namespace

TEST(DdsErrorStream, TwoProcessesUdpLoopbackNoGapsAtFullSpeed) {  // the default profile
  expect_lossless_stream("scantwin_participant", 4000, 1000);
}

TEST(DdsErrorStream, TwoProcessesSharedMemoryNoGapsAtFullSpeed) {  // the opt-in profile
  expect_lossless_stream("scantwin_participant_shm", 2000, 1000);
}

TEST(DdsLatched, LateJoinerGetsOnlyTheLastFrfAndFilterSet) {
  const int domain = private_domain_id(test_name());
  auto bus = make_bus(domain);
  auto status = bus->reader(topics::status);
  const pid_t peer = spawn({SCANTWIN_DDS_PEER, "latched", "--domain", std::to_string(domain)});
  ASSERT_GT(peer, 0);
  bool ready = false;
  StatusMsg s;
  const auto deadline = std::chrono::steady_clock::now() + 30s;
  while (!ready && std::chrono::steady_clock::now() < deadline) {
    while (status->take(s)) ready = ready || (s.process == "dds_test_peer" && s.text == "ready");
    if (!ready) bus->wait(100ms);
  }
  ASSERT_TRUE(ready) << "peer never reported ready";

  // Readers created after both samples were published: TRANSIENT_LOCAL + KEEP_LAST 1.
  auto late_bus = make_bus(domain);
  auto frf = late_bus->reader(topics::frf);
  auto filters = late_bus->reader(topics::filters);
  FrequencyResponseMsg got_frf;
  FilterSetMsg got_filters;
  bool have_frf = false, have_filters = false;
  const auto t0 = std::chrono::steady_clock::now();
  while ((!have_frf || !have_filters) && std::chrono::steady_clock::now() < t0 + 10s) {
    have_frf = have_frf || frf->take(got_frf);
    have_filters = have_filters || filters->take(got_filters);
    if (!have_frf || !have_filters) late_bus->wait(50ms);
  }
  const double latency = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_TRUE(have_frf);
  ASSERT_TRUE(have_filters);
  std::printf("[ info ] late joiner got FRF + filter set %.3f s after creating its readers\n", latency);

  const FrequencyResponseMsg want = make_test_frf(2, 1000);
  EXPECT_EQ(got_frf.frf_id, 2u);
  EXPECT_EQ(got_frf.source, want.source);
  EXPECT_TRUE(got_frf.measured);
  EXPECT_EQ(got_frf.freq_hz, want.freq_hz);
  EXPECT_EQ(got_frf.plant_re, want.plant_re);
  EXPECT_EQ(got_frf.plant_im, want.plant_im);
  EXPECT_EQ(got_frf.coherence, want.coherence);
  EXPECT_EQ(got_frf.controller_re, want.controller_re);
  EXPECT_EQ(got_frf.controller_im, want.controller_im);
  EXPECT_NO_THROW(validate(got_frf));

  EXPECT_EQ(got_filters.design_id, 2u);
  EXPECT_EQ(got_filters.designer, "dds_test_peer");
  EXPECT_EQ(got_filters.based_on_scan, 12u);
  ASSERT_EQ(got_filters.axes[0].filters.size(), 1u);
  EXPECT_DOUBLE_EQ(got_filters.axes[0].filters[0].omega_rad_s, 82.2);
  EXPECT_DOUBLE_EQ(got_filters.axes[0].filters[0].rho, 0.02325);
  EXPECT_DOUBLE_EQ(got_filters.axes[0].filters[0].eta, 0.011653);
  EXPECT_DOUBLE_EQ(got_filters.axes[0].predicted_rms_with, 25.49);
  EXPECT_TRUE(got_filters.axes[1].filters.empty());
  ASSERT_EQ(got_filters.axes[2].filters.size(), 2u);
  EXPECT_DOUBLE_EQ(got_filters.axes[2].filters[1].omega_rad_s, 200.0);
  EXPECT_FALSE(got_filters.axes[0].compensator.has_value());
  ASSERT_TRUE(got_filters.axes[2].compensator.has_value());
  EXPECT_EQ(got_filters.axes[2].compensator->kind, scantwin::LeadLagKind::lag);
  EXPECT_DOUBLE_EQ(got_filters.axes[2].compensator->w_z_rad_s, 600.0);
  EXPECT_DOUBLE_EQ(got_filters.axes[2].compensator->w_p_rad_s, 300.0);
  // alpha after each cascade stage (issue 20), bit for bit, on the axes that have them, in order.
  const FilterSetMsg want_filters = make_test_filter_set(2);
  for (int l = 0; l < scantwin::kNumAxes; ++l) {
    ASSERT_EQ(got_filters.axes[l].alpha_stages.size(), want_filters.axes[l].alpha_stages.size()) << scantwin::axis_name(l);
    for (std::size_t k = 0; k < want_filters.axes[l].alpha_stages.size(); ++k) {
      EXPECT_EQ(got_filters.axes[l].alpha_stages[k].what, want_filters.axes[l].alpha_stages[k].what);
      EXPECT_EQ(got_filters.axes[l].alpha_stages[k].sections, want_filters.axes[l].alpha_stages[k].sections);
      EXPECT_EQ(got_filters.axes[l].alpha_stages[k].alpha, want_filters.axes[l].alpha_stages[k].alpha);
    }
  }
  EXPECT_EQ(got_filters.axes[2].alpha_stages.size(), 3u);
  EXPECT_DOUBLE_EQ(got_filters.axes[2].predicted_rms_without, 41.5);  // the fields after the stages decode too

  // Only the last sample per topic: nothing else queued after a while.
  std::this_thread::sleep_for(500ms);
  EXPECT_FALSE(frf->take(got_frf));
  EXPECT_FALSE(filters->take(got_filters));

  // The process skeleton stops cleanly on SIGTERM.
  ASSERT_EQ(kill(peer, SIGTERM), 0);
  EXPECT_EQ(wait_exit(peer, 10s), 0);
  reap(peer);
}

TEST(DdsLiveliness, KilledWriterIsNoticedWithinTheLease) {
  const int domain = private_domain_id(test_name());
  auto bus = make_bus(domain);
  auto status = bus->reader(topics::status);
  // The peer on the shared-memory profile, so that its SIGKILL leaves a segment to clean (below).
  const pid_t peer = spawn({SCANTWIN_DDS_PEER, "hold", "--domain", std::to_string(domain), "--shm"});
  ASSERT_GT(peer, 0);
  ASSERT_TRUE(eventually([&] { return status->alive_writers() == 1; }, 30s)) << "peer never became alive";
  StatusMsg s;
  ASSERT_TRUE(eventually([&] { return status->take(s); }, 5s));
  EXPECT_EQ(s.text, "holding");
  EXPECT_EQ(s.pid, static_cast<std::uint32_t>(peer));

  ASSERT_EQ(kill(peer, SIGKILL), 0);
  const auto t0 = std::chrono::steady_clock::now();
  // Liveliness lease 1 s (profile): allow scheduling slack on a loaded machine, but well
  // under Fast DDS's 20 s default.
  EXPECT_TRUE(eventually([&] { return status->alive_writers() == 0; }, 4s));
  const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("[ info ] killed writer noticed after %.2f s\n", dt);
  // The participant lease (2 s) then removes the dead writer altogether.
  EXPECT_TRUE(eventually([&] { return status->matched_writers() == 0; }, 8s));
  EXPECT_EQ(wait_exit(peer, 5s), 128 + SIGKILL);
  // SIGKILL leaves the peer's shared-memory segment behind: exactly that one is stale.
  EXPECT_GE(remove_stale_fastdds_segments(), 1);
}

namespace {

// A long-lived writer (this process: latched FRF, error chunks streaming) and a reader process killed
// with SIGKILL under traffic and restarted, `cycles` times: every restart must get the latched FRF.
// A restarted process gets the participant id of the dead one (the lowest free), so this is the
// designer_restart scenario's situation repeated. Returns the cycles whose reader got no FRF in 10 s.
int restart_cycles_without_frf(const std::string& profile, int cycles) {
  const int domain = private_domain_id(test_name());
  auto bus = make_bus(domain, profile);
  auto frf = bus->writer(topics::frf);
  auto errors = bus->writer(topics::errors);
  auto status = bus->reader(topics::status);
  frf->write(make_test_frf(7, 1000));
  std::mt19937 rng(20261213);  // kill 0-400 ms after the FRF arrived: mid-stream
  std::uniform_int_distribution<int> kill_delay_ms(0, 400);
  std::uint64_t seq = 0;
  int failures = 0;
  auto pump = [&](std::chrono::milliseconds d) {  // stream chunks for d (1 per ~2 ms)
    const auto end = std::chrono::steady_clock::now() + d;
    while (std::chrono::steady_clock::now() < end) {
      errors->write(make_test_chunk(seq++, 1000));
      std::this_thread::sleep_for(2ms);
    }
  };
  for (int k = 0; k < cycles; ++k) {
    std::vector<std::string> args = {SCANTWIN_DDS_PEER, "reader", "--domain", std::to_string(domain)};
    if (profile == "scantwin_participant_shm") args.push_back("--shm");
    const pid_t peer = spawn(args);
    if (peer <= 0) return cycles;  // cannot spawn: counted as all failed
    bool got = false;
    StatusMsg s;
    const auto deadline = std::chrono::steady_clock::now() + 10s;
    while (!got && std::chrono::steady_clock::now() < deadline) {
      while (status->take(s)) got = got || (s.pid == static_cast<std::uint32_t>(peer) && s.text == "got FRF 7");
      if (!got) pump(20ms);
    }
    if (!got) {
      ++failures;
      std::printf("[ info ] cycle %d: the restarted reader got no FRF within 10 s\n", k);
    }
    pump(std::chrono::milliseconds(kill_delay_ms(rng)));
    kill(peer, SIGKILL);
    wait_exit(peer, 5s);
    reap(peer);
  }
  remove_stale_fastdds_segments();
  return failures;
}

}  // namespace

// The cause of a rare designer_restart failure: on the shared-memory profile a reader
// restarted after SIGKILL could stay deaf to a long-lived writer for good (the SHM variant below, run
// by hand on 2026-12-13: every restart deaf from the 6th cycle on; the twin and designer by hand: a
// deaf restart after 23 and 35 cycles). The default profile (UDPv4 on 127.0.0.1) must get every
// restart its FRF (150 of 150 cycles by hand, ~0.4 s each).
TEST(DdsRestart, ReaderKilledAndRestartedFortyTimesGetsTheLatchedFrfEveryTime) {
  EXPECT_EQ(restart_cycles_without_frf("scantwin_participant", 40), 0);
}

// The same on the opt-in shared-memory profile: fails with Fast DDS 2.9 (upstream issues 5053, 5469),
// hence disabled; run by hand with --gtest_also_run_disabled_tests to see whether an upgrade fixed it.
TEST(DdsRestart, DISABLED_SharedMemoryReaderKilledAndRestartedFortyTimesGetsTheLatchedFrfEveryTime) {
  EXPECT_EQ(restart_cycles_without_frf("scantwin_participant_shm", 40), 0);
}

namespace {

// Local addresses "a.b.c.d:port" of this process's UDP sockets (from /proc/self/fd and
// /proc/self/net/udp, matched by socket inode).
std::vector<std::pair<std::string, int>> own_udp_sockets() {
  std::set<std::string> inodes;
  if (DIR* d = opendir("/proc/self/fd")) {
    while (dirent* e = readdir(d)) {
      char buf[256];
      const std::string p = std::string("/proc/self/fd/") + e->d_name;
      const ssize_t n = readlink(p.c_str(), buf, sizeof(buf) - 1);
      if (n <= 0) continue;
      buf[n] = 0;
      std::string l(buf);
      if (l.rfind("socket:[", 0) == 0) inodes.insert(l.substr(8, l.size() - 9));
    }
    closedir(d);
  }
  std::vector<std::pair<std::string, int>> out;
  std::ifstream f("/proc/self/net/udp");
  std::string line;
  std::getline(f, line);  // header
  while (std::getline(f, line)) {
    std::istringstream is(line);
    std::string sl, local, remote, st, queues, tr, retr, uid, timeout, inode;
    is >> sl >> local >> remote >> st >> queues >> tr >> retr >> uid >> timeout >> inode;
    if (inodes.count(inode) == 0) continue;
    const unsigned long addr = std::stoul(local.substr(0, 8), nullptr, 16);  // little-endian hex
    const int port = static_cast<int>(std::stoul(local.substr(9), nullptr, 16));
    std::ostringstream a;
    a << (addr & 0xff) << "." << ((addr >> 8) & 0xff) << "." << ((addr >> 16) & 0xff) << "." << (addr >> 24);
    out.emplace_back(a.str(), port);
  }
  return out;
}

}  // namespace

TEST(DdsLocality, ShippedProfileBindsUdpToLoopbackOnlyAndNoMulticastPort) {
  const int domain = private_domain_id(test_name());
  const auto before = own_udp_sockets();
  for (const auto& s : before) std::printf("[ info ] pre-existing UDP socket %s:%d\n", s.first.c_str(), s.second);
  {
    auto bus = make_bus(domain);
    auto w = bus->writer(topics::errors);
    auto r = bus->reader(topics::frf);
    const auto socks = own_udp_sockets();
    ASSERT_GT(socks.size(), before.size()) << "the participant opened no UDP socket?";
    const int multicast_discovery_port = 7400 + 250 * domain;  // RTPS PB + DG * domain + d0
    for (const auto& s : socks) {
      std::printf("[ info ] UDP socket %s:%d\n", s.first.c_str(), s.second);
      EXPECT_EQ(s.first, "127.0.0.1") << "a socket is not bound to loopback (port " << s.second << ")";
      EXPECT_NE(s.second, multicast_discovery_port) << "multicast discovery port is open";
    }
  }
  // Everything closed again with the bus.
  EXPECT_EQ(own_udp_sockets().size(), before.size());
}

namespace {

// make_fastdds_bus(o) throws DdsSetupError, and its message names `needle`.
void expect_setup_error(const FastDdsBusOptions& o, const std::string& needle, const char* when_created) {
  try {
    make_fastdds_bus(o);
    ADD_FAILURE() << when_created;
  } catch (const DdsSetupError& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

}  // namespace

TEST(DdsSetup, MissingProfilesFileIsOneClearError) {
  FastDdsBusOptions o;
  o.domain_id = private_domain_id(test_name());
  o.profiles_file = "/nonexistent/scantwin_profiles.xml";
  expect_setup_error(o, "/nonexistent/scantwin_profiles.xml", "no error");
}

TEST(DdsSetup, UnknownParticipantProfileAndBadDomainAreRejected) {
  FastDdsBusOptions o;
  o.domain_id = private_domain_id(test_name());
  o.participant_profile = "no_such_profile";
  expect_setup_error(o, "no_such_profile", "no error");
  o.participant_profile = "scantwin_participant";
  o.domain_id = 233;
  EXPECT_THROW(make_fastdds_bus(o), std::invalid_argument);
}

TEST(DdsSetup, ProfileWithBuiltinTransportsIsRefusedBeforeAnyParticipantExists) {
  const std::string path = std::string(SCANTWIN_BINARY_DIR) + "/tests/dds/builtin_transports_" +
                           std::to_string(getpid()) + ".xml";
  std::filesystem::create_directories(std::string(SCANTWIN_BINARY_DIR) + "/tests/dds");  // not left to another test
  {
    std::ofstream f(path);
    f << R"(<?xml version="1.0" encoding="UTF-8" ?>
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles"><profiles>
  <participant profile_name="lan_multicast_)" << getpid() << R"("><rtps><name>x</name></rtps></participant>
</profiles></dds>)";
  }
  FastDdsBusOptions o;
  o.domain_id = private_domain_id(test_name());
  o.profiles_file = path;
  o.participant_profile = "lan_multicast_" + std::to_string(getpid());
  expect_setup_error(o, "useBuiltinTransports", "a participant with built-in transports was created");
  std::remove(path.c_str());
}

// A participant that publishes hostile payloads under our type names (a wrong encapsulation:
// XCDR2 0x0007, a payload cut to 10 bytes (12 on the wire), a sequence/string length of 0x7ffffff0, 256 random
// bytes, a CDR header followed by noise, then samples that decode but are out of range) used to
// terminate every reader (BadParamException out of take_next_sample). Now each is counted and
// dropped, and the valid samples after them arrive intact.
namespace {

// Runs `dds_test_peer hostile --topic <peer_topic>` at a reader of `topic` and takes until `valid`
// samples arrived and `rejected` were counted, or 30 s; then checks the peer wrote everything.
template <class T>
std::vector<T> take_after_hostile(const Topic<T>& topic, const char* peer_topic, std::size_t valid,
                                  std::size_t rejected, std::size_t& rejected_out, std::string& last_out) {
  const int domain = private_domain_id(test_name());
  auto bus_ptr = make_bus(domain);
  Bus& bus = *bus_ptr;
  auto reader_ptr = bus.reader(topic);
  Reader<T>& reader = *reader_ptr;
  const pid_t peer = spawn({SCANTWIN_DDS_PEER, "hostile", "--domain", std::to_string(domain), "--topic", peer_topic});
  EXPECT_GT(peer, 0);
  std::vector<T> got;
  T m;
  const auto deadline = std::chrono::steady_clock::now() + 30s;
  while ((got.size() < valid || reader.rejected_samples() < rejected) && std::chrono::steady_clock::now() < deadline) {
    while (reader.take(m)) got.push_back(m);
    if (got.size() < valid || reader.rejected_samples() < rejected) bus.wait(50ms);
  }
  EXPECT_EQ(wait_exit(peer, 30s), 0) << "hostile peer did not write every sample";
  reap(peer);
  std::this_thread::sleep_for(200ms);  // nothing more may arrive
  while (reader.take(m)) got.push_back(m);
  rejected_out = reader.rejected_samples();
  last_out = reader.last_rejection();
  std::printf("[ info ] %s: %zu rejected, last: %s\n", topic.name, rejected_out, last_out.c_str());
  return got;
}

}  // namespace

TEST(DdsHostilePeer, ErrorChunksThatCannotBeDecodedOrAreOutOfRangeAreCountedAndDropped) {
  std::size_t rejected = 0;
  std::string last;
  // 5 undecodable + region 5 of 4 + a NaN sample.
  const auto got = take_after_hostile(topics::errors, "errors", 3, 7, rejected, last);
  ASSERT_EQ(got.size(), 3u);
  for (std::uint64_t seq = 0; seq < 3; ++seq) {
    const ErrorChunkMsg want = make_test_chunk(seq, 10);
    EXPECT_EQ(got[seq].sequence_number, seq);
    EXPECT_EQ(got[seq].region, want.region);
    EXPECT_EQ(got[seq].samples, want.samples);
  }
  EXPECT_EQ(rejected, 7u) << last;
  EXPECT_NE(last.find("non-finite"), std::string::npos) << last;
}

TEST(DdsHostilePeer, FilterSetsThatCannotBeDecodedOrAreOutOfRangeAreCountedAndDropped) {
  std::size_t rejected = 0;
  std::string last;
  // 5 undecodable + 33 cascade stages + a stage's NaN alpha + 17 filters on one axis.
  const auto got = take_after_hostile(topics::filters, "filters", 3, 8, rejected, last);
  ASSERT_EQ(got.size(), 3u);
  for (std::uint32_t id = 1; id <= 3; ++id) {
    const FilterSetMsg want = make_test_filter_set(id);
    const FilterSetMsg& f = got[id - 1];
    EXPECT_EQ(f.design_id, id);
    EXPECT_EQ(f.designer, want.designer);
    EXPECT_EQ(f.based_on_scan, want.based_on_scan);
    ASSERT_EQ(f.axes[0].filters.size(), 1u);
    EXPECT_EQ(f.axes[0].filters[0].omega_rad_s, want.axes[0].filters[0].omega_rad_s);
    EXPECT_EQ(f.axes[2].filters.size(), 2u);
    EXPECT_EQ(f.axes[0].alpha_stages.size(), want.axes[0].alpha_stages.size());
  }
  EXPECT_EQ(rejected, 8u) << last;
  EXPECT_NE(last.find("17 peak filters"), std::string::npos) << last;
}

// Readiness by role (stage_sim's --wait-reader-roles): a writer names the participants of its
// matched readers, as they announced themselves, and forgets one that left.
TEST(DdsDiscovery, AWriterNamesTheParticipantsOfItsMatchedReaders) {
  const int domain = private_domain_id(test_name());
  auto twin = make_bus(domain, "scantwin_participant", "stage_sim");
  auto writer = twin->writer(topics::errors);
  auto monitor = make_bus(domain, "scantwin_participant", "monitor");
  auto designer = make_bus(domain, "scantwin_participant", "designer");
  auto r1 = monitor->reader(topics::errors);
  auto r2 = designer->reader(topics::errors);
  const std::vector<std::string> both = {"designer", "monitor"};
  auto wait_for = [&](const std::vector<std::string>& want) {
    const auto end = std::chrono::steady_clock::now() + 20s;
    while (writer->matched_reader_participants() != want && std::chrono::steady_clock::now() < end) twin->wait(50ms);
    return writer->matched_reader_participants();
  };
  EXPECT_EQ(wait_for(both), both);
  EXPECT_EQ(writer->matched_readers(), 2);
  r1.reset();  // the monitor's reader goes away
  EXPECT_EQ(wait_for({"designer"}), std::vector<std::string>{"designer"});
}
