// Second process of the multi-process Fast DDS tests (tests/dds/test_dds_transport.cpp).
//   dds_test_peer errors  --domain D [--shm] --count N --samples S   publish N error chunks, then exit 0
//   dds_test_peer latched --domain D                                 publish FRF 1, 2 and filter sets 1, 2,
//                                                                    a "ready" status, then wait for SIGTERM
//   dds_test_peer hold    --domain D                                 publish a status, wait for a signal
//   dds_test_peer reader  --domain D [--shm]                         read the FRF and error topics (like the
//                                                                    designer): status "got FRF <id>" once
//                                                                    the latched FRF arrived, then keep
//                                                                    draining until a signal
// --shm: the opt-in shared-memory participant profile instead of the default (UDPv4 127.0.0.1).
// Built on the process skeleton of idl/node_app.h (SIGINT/SIGTERM -> stop -> exit 0).
#include <CLI/CLI.hpp>
#include <atomic>
#include <cstdio>
#include <thread>

#include "idl/fastdds/fastdds_bus.h"
#include "idl/app/node_app.h"
#include "tests/idl/fastdds/dds_test_util.h"

using namespace scantwin::net;

namespace {

struct PeerOptions {
  std::string mode;
  int domain = 0;
  bool shm = false;  // the opt-in shared-memory profile instead of the default (UDPv4 127.0.0.1)
  std::uint64_t count = 1000;
  std::size_t samples = 1000;
  std::uint64_t ack_window = 128;  // wait for acknowledgments every this many chunks
};

class Peer final : public Application {
 public:
  explicit Peer(PeerOptions o) : o_(std::move(o)) {
    FastDdsBusOptions bo;
    bo.domain_id = o_.domain;
    bo.participant_profile = o_.shm ? "scantwin_participant_shm" : "scantwin_participant";
    bo.participant_name = "dds_test_peer";
    bus_ = make_fastdds_bus(bo);
    status_ = bus_->writer(topics::status);
  }
  void stop() override {
    stop_.store(true);
    bus_->wake();
  }
  int run() override {
    if (o_.mode == "errors") return run_errors();
    if (o_.mode == "latched") return run_latched();
    if (o_.mode == "reader") return run_reader();
    return run_hold();
  }

 private:
  void status(const std::string& text) {
    StatusMsg s;
    s.process = "dds_test_peer";
    s.pid = static_cast<std::uint32_t>(getpid());
    s.sequence_number = status_seq_++;
    s.state = ProcessState::running;
    s.event = StatusEvent::info;
    s.text = text;
    status_->write(s);
  }
  void wait_for_stop() {
    while (!stop_.load()) bus_->wait(std::chrono::milliseconds(200));
  }
  int run_errors() {
    auto w = bus_->writer(topics::errors);
    const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(20);
    while (w->matched_readers() < 1) {
      if (stop_.load() || std::chrono::steady_clock::now() > end) {
        std::fprintf(stderr, "dds_test_peer: no reader matched within 20 s\n");
        return 3;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    for (std::uint64_t seq = 0; seq < o_.count && !stop_.load(); ++seq) {
      w->write(testing::make_test_chunk(seq, o_.samples));
      if ((seq + 1) % o_.ack_window == 0 && !w->wait_for_acknowledgments(std::chrono::seconds(5))) {
        std::fprintf(stderr, "dds_test_peer: acknowledgments timed out at chunk %llu\n",
                     static_cast<unsigned long long>(seq));
        return 4;
      }
    }
    if (!w->wait_for_acknowledgments(std::chrono::seconds(10))) {
      std::fprintf(stderr, "dds_test_peer: final acknowledgments timed out\n");
      return 4;
    }
    return 0;
  }
  int run_latched() {
    auto frf = bus_->writer(topics::frf);
    auto filters = bus_->writer(topics::filters);
    frf->write(testing::make_test_frf(1, 1000));
    filters->write(testing::make_test_filter_set(1));
    frf->write(testing::make_test_frf(2, 1000));
    filters->write(testing::make_test_filter_set(2));
    status("ready");
    wait_for_stop();
    return 0;
  }
  int run_reader() {
    auto frf = bus_->reader(topics::frf);
    auto errors = bus_->reader(topics::errors);
    FrequencyResponseMsg f;
    ErrorChunkMsg c;
    bool reported = false;
    while (!stop_.load()) {
      while (frf->take(f))
        if (!reported) {
          status("got FRF " + std::to_string(f.frf_id));
          reported = true;
        }
      while (errors->take(c)) {
      }
      bus_->wait(std::chrono::milliseconds(50));
    }
    return 0;
  }
  int run_hold() {
    status("holding");
    wait_for_stop();
    return 0;
  }

  PeerOptions o_;
  std::unique_ptr<Bus> bus_;
  std::unique_ptr<Writer<StatusMsg>> status_;
  std::uint64_t status_seq_ = 0;
  std::atomic<bool> stop_{false};
};

}  // namespace

int main(int argc, char** argv) {
  PeerOptions o;
  CLI::App app{"ScanTwin DDS test peer"};
  app.add_option("mode", o.mode, "errors | latched | hold | reader")
      ->required()
      ->check(CLI::IsMember({"errors", "latched", "hold", "reader"}));
  app.add_option("--domain", o.domain, "DDS domain id")->required();
  app.add_flag("--shm", o.shm, "the shared-memory participant profile (scantwin_participant_shm)");
  app.add_option("--count", o.count, "error chunks to publish");
  app.add_option("--samples", o.samples, "samples per chunk");
  app.add_option("--ack-window", o.ack_window, "chunks between acknowledgment waits")->check(CLI::PositiveNumber);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  return run_application("dds_test_peer", [&] { return std::make_unique<Peer>(o); });
}
