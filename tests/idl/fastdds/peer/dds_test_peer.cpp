// Second process of the multi-process Fast DDS tests (tests/dds/test_dds_transport.cpp).
//   dds_test_peer errors  --domain D [--shm] --count N --samples S   publish N error chunks, then exit 0
//   dds_test_peer latched --domain D                                 publish FRF 1, 2 and filter sets 1, 2,
//                                                                    a "ready" status, then wait for SIGTERM
//   dds_test_peer hold    --domain D                                 publish a status, wait for a signal
//   dds_test_peer hostile --domain D --topic errors|filters          on that topic, under our type name but
//                                                                    with a raw-bytes TopicDataType: the
//                                                                    hostile payloads of kHostilePayloads,
//                                                                    then 3 valid samples (chunks 0, 1, 2 of
//                                                                    10 samples / filter sets 1, 2, 3); exit 0
//   dds_test_peer reader  --domain D [--shm]                         read the FRF and error topics (like the
//                                                                    designer): status "got FRF <id>" once
//                                                                    the latched FRF arrived, then keep
//                                                                    draining until a signal
//   dds_test_peer attack  --domain D [--run-id R] [--security DIR --identity NAME [--no-access-control]]
//                         [--duration S]                             a raw participant that publishes filter
//                                                                    sets on scantwin/filters every 50 ms for S
//                                                                    s (design ids 500, 501, ...; alternately
//                                                                    EMPTY and a plausible x filter, designer
//                                                                    'designer'), then prints "attack: N sets
//                                                                    written, M readers matched at most" and
//                                                                    exits 0. Credentials: none (no --security),
//                                                                    or DIR/ca.pem, DIR/NAME/{cert,key}.pem and
//                                                                    DIR's signed governance and permissions;
//                                                                    --no-access-control leaves out its own
//                                                                    access-control plugin (so its own stack does
//                                                                    not refuse the writer: only the others'
//                                                                    can). Exit 6: its own stack refused the
//                                                                    participant (e.g. an expired certificate),
//                                                                    7: refused the writer (no permission).
// --shm: the opt-in shared-memory participant profile instead of the default (UDPv4 127.0.0.1).
// Built on the process skeleton of idl/node_app.h (SIGINT/SIGTERM -> stop -> exit 0).
#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <random>
#include <thread>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include "idl/fastdds/idl_convert.h"
#include "scantwin_msgsPubSubTypes.h"

#include "idl/fastdds/fastdds_bus.h"
#include "idl/app/node_app.h"
#include "tests/idl/fastdds/dds_test_util.h"

using namespace scantwin::net;

namespace {

namespace fdds = eprosima::fastdds::dds;
using eprosima::fastrtps::rtps::SerializedPayload_t;

// Our generated type with a serialize() that writes what `mode` says instead of the sample:
// "valid" the sample itself; the others are the hostile payloads the reader must survive.
// The hostile samples' design id is kMarker, so the u32 that follows it in the CDR stream (the
// length of ErrorChunk.samples, of FilterSet.designer) can be found and forged.
constexpr std::uint32_t kMarker = 0x5ca17e18u;

struct ParticipantRefused : std::runtime_error {
  using std::runtime_error::runtime_error;
};
struct WriterRefused : std::runtime_error {
  using std::runtime_error::runtime_error;
};

template <class PubSub>
class HostileType final : public PubSub {
 public:
  std::string mode = "valid";

  bool serialize(void* data, SerializedPayload_t* p) override {
    if (mode == "random" || mode == "random-cdr") {
      std::mt19937 rng(18);
      const std::uint32_t n = std::min<std::uint32_t>(256, p->max_size);
      for (std::uint32_t i = 0; i < n; ++i) p->data[i] = static_cast<unsigned char>(rng());
      if (mode == "random-cdr") {  // a valid CDR little-endian header, then noise
        p->data[0] = 0x00; p->data[1] = 0x01; p->data[2] = 0x00; p->data[3] = 0x00;
      }
      p->length = n;
      return true;
    }
    if (!PubSub::serialize(data, p)) return false;
    if (mode == "xcdr2") {
      p->data[1] = 0x07;  // PLAIN_CDR2 little endian: fastcdr 1 throws BadParamException
    } else if (mode == "truncated") {
      p->length = std::min<std::uint32_t>(p->length, 10);
    } else if (mode == "huge-length") {
      for (std::uint32_t i = 4; i + 8 <= p->length; i += 4) {
        std::uint32_t v;
        std::memcpy(&v, p->data + i, 4);
        if (v != kMarker) continue;
        const std::uint32_t huge = 0x7ffffff0u;
        std::memcpy(p->data + i + 4, &huge, 4);
        return true;
      }
      std::fprintf(stderr, "dds_test_peer: marker not found\n");
      return false;
    }
    return true;
  }
};

// The hostile payloads, in the order published; the test counts them.
const std::vector<std::string> kHostileEncodings = {"xcdr2", "truncated", "huge-length", "random", "random-cdr"};

// One raw participant (our profile) with one writer of `topic` under the generated type's name.
template <class PubSub>
class HostileWriter {
 public:
  using Properties = std::vector<std::pair<std::string, std::string>>;
  HostileWriter(int domain, const std::string& topic, const std::string& profile, const Properties& props = {}) {
    auto* factory = fdds::DomainParticipantFactory::get_instance();
    fdds::DomainParticipantQos qos;  // the profiles file is loaded by the peer's FastDdsBus (or main)
    if (factory->get_participant_qos_from_profile("scantwin_participant", qos) != ReturnOk())
      throw std::runtime_error("hostile: no participant profile");
    qos.name("dds_test_peer_hostile");
    for (const auto& [k, v] : props) qos.properties().properties().emplace_back(k, v);
    participant_ = factory->create_participant(domain, qos);
    if (participant_ == nullptr) throw ParticipantRefused("hostile: create_participant failed");
    type_ = new HostileType<PubSub>();
    fdds::TypeSupport ts(type_);
    if (ts.register_type(participant_) != ReturnOk()) throw std::runtime_error("hostile: register_type failed");
    topic_ = participant_->create_topic(topic, ts.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
    publisher_ = participant_->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
    if (topic_ == nullptr || publisher_ == nullptr) throw std::runtime_error("hostile: topic/publisher failed");
    writer_ = publisher_->create_datawriter_with_profile(topic_, profile);
    if (writer_ == nullptr) {
      participant_->delete_contained_entities();
      fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
      throw WriterRefused("hostile: create_datawriter_with_profile failed");
    }
  }
  ~HostileWriter() {
    participant_->delete_contained_entities();
    fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
  }
  int matched_readers() const {
    fdds::PublicationMatchedStatus st;
    return writer_->get_publication_matched_status(st) == ReturnOk() ? st.current_count : 0;
  }
  // One write, without waiting for acknowledgments (nobody may ever match).
  bool write_now(typename PubSub::type& sample) {
    type_->mode = "valid";
    return writer_->write(&sample);
  }
  bool wait_for_reader(std::chrono::seconds timeout) {
    const auto end = std::chrono::steady_clock::now() + timeout;
    fdds::PublicationMatchedStatus st;
    while (std::chrono::steady_clock::now() < end) {
      if (writer_->get_publication_matched_status(st) == ReturnOk() && st.current_count > 0) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return false;
  }
  // Publishes `sample` encoded as `mode`, and waits until the reader acknowledged it (the
  // latched topic keeps one sample: the next write must not replace an unread one).
  bool write(const std::string& mode, typename PubSub::type& sample) {
    type_->mode = mode;
    if (!writer_->write(&sample)) return false;
    const bool acked = writer_->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(5, 0)) == ReturnOk();
    std::this_thread::sleep_for(std::chrono::milliseconds(30));
    return acked;
  }

 private:
  static eprosima::fastrtps::types::ReturnCode_t ReturnOk() { return eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK; }
  fdds::DomainParticipant* participant_ = nullptr;
  fdds::Topic* topic_ = nullptr;
  fdds::Publisher* publisher_ = nullptr;
  fdds::DataWriter* writer_ = nullptr;
  HostileType<PubSub>* type_ = nullptr;  // owned by the registered TypeSupport
};

struct PeerOptions {
  std::string mode;
  std::string security_dir, identity;  // attack: credentials (none when security_dir is empty)
  bool no_access_control = false;
  double duration_s = 30;
  std::uint64_t run_id = 0;
  std::string topic = "errors";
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
    if (o_.mode == "hostile") return o_.topic == "errors" ? run_hostile_errors() : run_hostile_filters();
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
  // Every hostile payload, then the valid samples; 0 when all were written and acknowledged.
  int run_hostile_errors() {
    HostileWriter<scantwin::msg::ErrorChunkPubSubType> w(o_.domain, topics::errors.name, topics::errors.qos_profile);
    if (!w.wait_for_reader(std::chrono::seconds(20))) return 3;
    scantwin::msg::ErrorChunk d;
    bool ok = true;
    ErrorChunkMsg base = testing::make_test_chunk(7, 10);
    base.design_id = kMarker;
    to_idl(base, d);
    for (const auto& mode : kHostileEncodings) ok = w.write(mode, d) && ok;
    ErrorChunkMsg bad = testing::make_test_chunk(7, 10);
    bad.region = 5;  // of 4
    to_idl(bad, d);
    ok = w.write("valid", d) && ok;
    bad = testing::make_test_chunk(7, 10);
    bad.samples[3] = std::nan("");
    to_idl(bad, d);
    ok = w.write("valid", d) && ok;
    for (std::uint64_t seq = 0; seq < 3; ++seq) {
      to_idl(testing::make_test_chunk(seq, 10), d);
      ok = w.write("valid", d) && ok;
    }
    return ok ? 0 : 4;
  }
  int run_hostile_filters() {
    HostileWriter<scantwin::msg::FilterSetPubSubType> w(o_.domain, topics::filters.name, topics::filters.qos_profile);
    if (!w.wait_for_reader(std::chrono::seconds(20))) return 3;
    scantwin::msg::FilterSet d;
    bool ok = true;
    to_idl(testing::make_test_filter_set(kMarker), d);
    for (const auto& mode : kHostileEncodings) ok = w.write(mode, d) && ok;
    FilterSetMsg bad = testing::make_test_filter_set(7);
    bad.axes[1].filters.assign(kMaxFiltersPerAxis, scantwin::PeakFilter{100.0, 0.5, 0.1});
    to_idl(bad, d);
    d.axes()[1].filters().push_back(d.axes()[1].filters().back());  // 17: past the IDL bound
    ok = w.write("valid", d) && ok;
    for (std::uint32_t id = 1; id <= 3; ++id) {
      to_idl(testing::make_test_filter_set(id), d);
      ok = w.write("valid", d) && ok;
    }
    return ok ? 0 : 4;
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

// The attack mode (see the header): filter sets at whoever matches, for duration_s.
int run_attack(const PeerOptions& o) {
  std::atomic<bool> stop{false};
  StopSignalWatcher signals;
  signals.on_stop([&] { stop.store(true); });
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  factory->load_profiles();
  factory->load_XML_profiles_file(default_dds_profiles_file());
  HostileWriter<scantwin::msg::FilterSetPubSubType>::Properties props;
  if (!o.security_dir.empty()) {
    const std::string d = std::filesystem::absolute(o.security_dir).string();
    props = {{"dds.sec.auth.plugin", "builtin.PKI-DH"},
             {"dds.sec.auth.builtin.PKI-DH.identity_ca", "file://" + d + "/ca.pem"},
             {"dds.sec.auth.builtin.PKI-DH.identity_certificate", "file://" + d + "/" + o.identity + "/cert.pem"},
             {"dds.sec.auth.builtin.PKI-DH.private_key", "file://" + d + "/" + o.identity + "/key.pem"},
             {"dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC"}};
    if (!o.no_access_control) {
      props.push_back({"dds.sec.access.plugin", "builtin.Access-Permissions"});
      props.push_back({"dds.sec.access.builtin.Access-Permissions.permissions_ca", "file://" + d + "/ca.pem"});
      props.push_back({"dds.sec.access.builtin.Access-Permissions.governance", "file://" + d + "/governance.p7s"});
      props.push_back({"dds.sec.access.builtin.Access-Permissions.permissions", "file://" + d + "/permissions.p7s"});
    }
  }
  try {
    HostileWriter<scantwin::msg::FilterSetPubSubType> w(o.domain, topics::filters.name, topics::filters.qos_profile, props);
    scantwin::msg::FilterSet d;
    std::uint64_t written = 0;
    int matched = 0;
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(o.duration_s);
    for (std::uint32_t id = 500; !stop.load() && std::chrono::steady_clock::now() < end; ++id) {
      FilterSetMsg f;  // the attacks: an EMPTY set (undoes the designer's filter), a plausible one
      f.design_id = id;
      f.designer = "designer";  // a self-declared name: the twin must not believe it
      if (id % 2 == 1) f.axes[0].filters.push_back(scantwin::PeakFilter{2 * M_PI * 6.0, 1.0, 0.01});
      to_idl(f, d);
      d.run_id(o.run_id);
      if (w.write_now(d)) ++written;
      matched = std::max(matched, w.matched_readers());
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    std::printf("attack: %llu sets written, %d readers matched at most\n", static_cast<unsigned long long>(written), matched);
    std::fflush(stdout);
  } catch (const ParticipantRefused& e) {
    std::printf("attack: own participant refused by its DDS stack (%s)\n", e.what());
    return 6;
  } catch (const WriterRefused& e) {
    std::printf("attack: own filter writer refused by its DDS stack (%s)\n", e.what());
    return 7;
  }
  signals.on_stop(nullptr);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  PeerOptions o;
  CLI::App app{"ScanTwin DDS test peer"};
  app.add_option("mode", o.mode, "errors | latched | hold | reader | hostile | attack")
      ->required()
      ->check(CLI::IsMember({"errors", "latched", "hold", "reader", "hostile", "attack"}));
  app.add_option("--security", o.security_dir, "attack: PKI folder of the credentials");
  app.add_option("--identity", o.identity, "attack: identity sub-folder of --security (cert.pem, key.pem)");
  app.add_flag("--no-access-control", o.no_access_control, "attack: without its own access-control plugin");
  app.add_option("--duration", o.duration_s, "attack: seconds");
  app.add_option("--run-id", o.run_id, "attack: run id written into the sets");
  app.add_option("--topic", o.topic, "hostile: errors | filters")->check(CLI::IsMember({"errors", "filters"}));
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
  if (o.mode == "attack") return run_attack(o);
  return run_application("dds_test_peer", [&] { return std::make_unique<Peer>(o); });
}
