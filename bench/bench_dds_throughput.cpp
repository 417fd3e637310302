// Error-stream throughput between two processes over Fast DDS 2.9, with the shipped
// profile (idl/scantwin_dds_profiles.xml) and the twin's chunk size (default 1000 samples
// x 6 axes x 8 B = 48 KB), over shared memory and over UDPv4 (127.0.0.1) only.
//
//   raw-free : bare Fast DDS API (generated type, DataWriter::write in a loop, reader listener
//              counting); writer never waits. KEEP_LAST may then drop samples: reported.
//   raw-ack  : the same, writer waits for acknowledgments every --window chunks (0 lost).
//   bus      : the project's adapter (idl/fastdds_bus.cpp: conversion + queue), same window.
// The reader is this program re-executed with --role reader; it prints its measurement.
// Usage: bench_dds_throughput [--chunks N] [--samples S] [--window W] [--domain D]
#include <CLI/CLI.hpp>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <string>
#include <thread>
#include <vector>

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include "idl/fastdds/fastdds_bus.h"
#include "scantwin_msgsPubSubTypes.h"

extern char** environ;

namespace fdds = eprosima::fastdds::dds;
using eprosima::fastrtps::types::ReturnCode_t;
using Clock = std::chrono::steady_clock;

namespace {

struct Opts {
  std::string role = "writer";
  std::string mode = "all";       // raw-free | raw-ack | bus | all
  std::string transport = "all";  // shm | udp | all
  std::uint64_t chunks = 20000;  // 5000 lasts under 1 s per mode: ratios then scatter 0.6-1.9 (bench/RESULTS.md)
  std::size_t samples = 1000;
  std::uint64_t window = 128;
  int domain = 150;
};

std::string profile_of(const std::string& transport) {
  return transport == "udp" ? "scantwin_participant" : "scantwin_participant_shm";  // UDP is the default
}

// The bus mode's participant (the nodes' code path: FastDdsBus, our XML profile).
std::unique_ptr<scantwin::net::Bus> make_bench_bus(const Opts& o, const std::string& transport) {
  scantwin::net::FastDdsBusOptions bo;
  bo.domain_id = o.domain;
  bo.participant_profile = profile_of(transport);
  return scantwin::net::make_fastdds_bus(bo);
}

[[noreturn]] void die(const std::string& what) {
  std::fprintf(stderr, "bench_dds_throughput: %s\n", what.c_str());
  std::exit(1);
}

// Bare Fast DDS entities built from the same profiles the project uses.
struct RawParticipant {
  fdds::DomainParticipant* p = nullptr;
  fdds::Topic* topic = nullptr;
  explicit RawParticipant(const Opts& o, const std::string& transport) {
    auto* f = fdds::DomainParticipantFactory::get_instance();
    if (f->load_profiles() != ReturnCode_t::RETCODE_OK) die("load_profiles failed");
    if (f->load_XML_profiles_file(scantwin::net::default_dds_profiles_file()) != ReturnCode_t::RETCODE_OK)
      die("load_XML_profiles_file failed");
    fdds::DomainParticipantQos q;
    if (f->get_participant_qos_from_profile(profile_of(transport), q) != ReturnCode_t::RETCODE_OK ||
        q.transport().use_builtin_transports)
      die("bad participant profile");
    p = f->create_participant(o.domain, q);
    if (p == nullptr) die("create_participant failed");
    fdds::TypeSupport t(new scantwin::msg::ErrorChunkPubSubType());
    if (t.register_type(p) != ReturnCode_t::RETCODE_OK) die("register_type failed");
    topic = p->create_topic(scantwin::net::topics::errors.name, t.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
    if (topic == nullptr) die("create_topic failed");
  }
  ~RawParticipant() {
    p->delete_contained_entities();
    fdds::DomainParticipantFactory::get_instance()->delete_participant(p);
  }
};

struct Count {
  std::atomic<std::uint64_t> received{0}, gaps{0}, next{0};
  Clock::time_point first{}, last{};
  void add(std::uint64_t seq) {
    if (received.load() == 0) first = Clock::now();
    if (seq != next.load()) gaps += 1;
    next = seq + 1;
    received += 1;
    last = Clock::now();
  }
};

class RawListener : public fdds::DataReaderListener {
 public:
  explicit RawListener(Count& c) : c_(c) {}
  void on_data_available(fdds::DataReader* r) override {
    fdds::SampleInfo info;
    while (r->take_next_sample(&s_, &info) == ReturnCode_t::RETCODE_OK)
      if (info.valid_data) c_.add(s_.sequence_number());
  }

 private:
  Count& c_;
  scantwin::msg::ErrorChunk s_;
};

// Reader process: counts until the last sequence number arrived or 5 s of silence.
int run_reader(const Opts& o, const std::string& mode, const std::string& transport) {
  Count c;
  auto report = [&] {
    const double secs = std::chrono::duration<double>(c.last - c.first).count();
    const double rate = c.received > 1 ? (c.received - 1) / std::max(secs, 1e-9) : 0.0;
    const double mb = rate * o.samples * 6 * 8 / 1e6;
    std::printf("%-8s %-4s %8llu/%-8llu %6llu lost %10.0f chunks/s %8.1f MB/s\n", mode.c_str(),
                transport.c_str(), (unsigned long long)c.received.load(), (unsigned long long)o.chunks,
                (unsigned long long)(o.chunks - c.received.load()), rate, mb);
    std::fflush(stdout);
  };
  auto done = [&] { return c.next.load() >= o.chunks; };
  auto wait_done = [&] {
    auto last_change = Clock::now();
    std::uint64_t seen = 0;
    while (!done()) {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
      if (c.received.load() != seen) {
        seen = c.received.load();
        last_change = Clock::now();
      } else if (Clock::now() - last_change > std::chrono::seconds(seen ? 5 : 30)) {
        break;
      }
    }
  };
  if (mode == "bus") {
    auto bus = make_bench_bus(o, transport);
    auto r = bus->reader(scantwin::net::topics::errors);
    scantwin::net::ErrorChunkMsg m;
    auto last_change = Clock::now();
    while (!done() && Clock::now() - last_change < std::chrono::seconds(c.received ? 5 : 30)) {
      if (r->take(m)) {
        c.add(m.sequence_number);
        last_change = Clock::now();
      } else {
        bus->wait(std::chrono::milliseconds(50));
      }
    }
    report();
  } else {
    RawParticipant rp(o, transport);
    RawListener l(c);
    fdds::Subscriber* s = rp.p->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
    if (s == nullptr) die("create_subscriber failed");
    fdds::DataReader* r = s->create_datareader_with_profile(rp.topic, scantwin::net::topics::errors.qos_profile, &l,
                                                            fdds::StatusMask::data_available());
    if (r == nullptr) die("create_datareader_with_profile failed");
    wait_done();
    r->set_listener(nullptr);
    report();
  }
  return 0;
}

void fill(scantwin::msg::ErrorChunk& c, std::uint64_t seq, std::size_t samples) {
  c.sequence_number(seq);
  c.scan_id(1);
  c.region(1);
  c.regions_in_scan(4);
  c.first_sample(seq * samples);
  c.region_samples(static_cast<uint32_t>(samples * 100));
  c.sample_period_s(1e-3);
  c.samples().resize(samples * 6);
  for (std::size_t i = 0; i < c.samples().size(); ++i) c.samples()[i] = static_cast<double>(seq + i);
}

pid_t spawn_reader(const Opts& o, const std::string& mode, const std::string& transport) {
  std::vector<std::string> a = {"/proc/self/exe", "--role", "reader", "--mode", mode, "--transport", transport,
                                "--chunks", std::to_string(o.chunks), "--samples", std::to_string(o.samples),
                                "--domain", std::to_string(o.domain)};
  std::vector<char*> argv;
  for (auto& s : a) argv.push_back(s.data());
  argv.push_back(nullptr);
  char exe[4096];
  const ssize_t n = readlink("/proc/self/exe", exe, sizeof(exe) - 1);
  if (n <= 0) die("readlink /proc/self/exe");
  exe[n] = 0;
  pid_t pid = -1;
  if (posix_spawn(&pid, exe, nullptr, nullptr, argv.data(), environ) != 0) die("posix_spawn failed");
  return pid;
}

void run_writer(const Opts& o, const std::string& mode, const std::string& transport) {
  const pid_t reader = spawn_reader(o, mode, transport);
  const auto matched_deadline = Clock::now() + std::chrono::seconds(30);
  if (mode == "bus") {
    auto bus = make_bench_bus(o, transport);
    auto w = bus->writer(scantwin::net::topics::errors);
    while (w->matched_readers() < 1 && Clock::now() < matched_deadline)
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    scantwin::net::ErrorChunkMsg m;
    m.samples.resize(o.samples * 6);
    for (std::uint64_t seq = 0; seq < o.chunks; ++seq) {
      m.sequence_number = seq;
      for (std::size_t i = 0; i < m.samples.size(); ++i) m.samples[i] = static_cast<double>(seq + i);
      w->write(m);
      if ((seq + 1) % o.window == 0) w->wait_for_acknowledgments(std::chrono::seconds(5));
    }
    w->wait_for_acknowledgments(std::chrono::seconds(10));
    int st = 0;
    waitpid(reader, &st, 0);
  } else {
    RawParticipant rp(o, transport);
    fdds::Publisher* pub = rp.p->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
    if (pub == nullptr) die("create_publisher failed");
    fdds::DataWriter* w = pub->create_datawriter_with_profile(rp.topic, scantwin::net::topics::errors.qos_profile);
    if (w == nullptr) die("create_datawriter_with_profile failed");
    fdds::PublicationMatchedStatus ms;
    while (Clock::now() < matched_deadline) {
      w->get_publication_matched_status(ms);
      if (ms.current_count > 0) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    scantwin::msg::ErrorChunk c;
    const eprosima::fastrtps::Duration_t ack_timeout(5, 0);
    for (std::uint64_t seq = 0; seq < o.chunks; ++seq) {
      fill(c, seq, o.samples);
      if (!w->write(&c)) die("write failed");
      if (mode == "raw-ack" && (seq + 1) % o.window == 0) w->wait_for_acknowledgments(ack_timeout);
    }
    w->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(10, 0));
    int st = 0;
    waitpid(reader, &st, 0);
  }
}

}  // namespace

int main(int argc, char** argv) {
  Opts o;
  CLI::App app{"Fast DDS error-stream throughput (two processes)"};
  app.add_option("--role", o.role)->check(CLI::IsMember({"writer", "reader"}));
  app.add_option("--mode", o.mode)->check(CLI::IsMember({"raw-free", "raw-ack", "bus", "all"}));
  app.add_option("--transport", o.transport)->check(CLI::IsMember({"shm", "udp", "all"}));
  app.add_option("--chunks", o.chunks, "chunks per mode (default 20000)")->check(CLI::PositiveNumber);
  app.add_option("--samples", o.samples)->check(CLI::Range(1, 1024));
  app.add_option("--window", o.window, "chunks between acknowledgment waits")->check(CLI::PositiveNumber);
  app.add_option("--domain", o.domain)->check(CLI::Range(0, 232));
  CLI11_PARSE(app, argc, argv);
  if (o.role == "reader") return run_reader(o, o.mode, o.transport);
  std::printf("# %llu chunks of %zu samples (%.1f KB), ack window %llu, host: %u cores\n",
              (unsigned long long)o.chunks, o.samples, o.samples * 48.0 / 1000.0, (unsigned long long)o.window,
              std::thread::hardware_concurrency());
  std::printf("%-8s %-4s %17s %11s %17s %12s\n", "mode", "tr", "received", "", "rate", "");
  std::fflush(stdout);
  const std::vector<std::string> modes =
      o.mode == "all" ? std::vector<std::string>{"raw-free", "raw-ack", "bus"} : std::vector<std::string>{o.mode};
  const std::vector<std::string> trs =
      o.transport == "all" ? std::vector<std::string>{"shm", "udp"} : std::vector<std::string>{o.transport};
  for (const auto& t : trs)
    for (const auto& m : modes) run_writer(o, m, t);
  return 0;
}
