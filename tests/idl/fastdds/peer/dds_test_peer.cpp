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
//   dds_test_peer malformed --domain D [--run-id R] [--security DIR --identity NAME [--no-access-control]]
//                           [--duration S] [--period-ms P]       on EVERY topic of idl/topics.h (frf, errors,
//                                                                    filters, rms, status, design_requests), one
//                                                                    raw writer each that sends every P ms (200)
//                                                                    for S s the hostile payloads of
//                                                                    kHostileEncodings (huge-length: not on rms,
//                                                                    which has no sequence or string) and the
//                                                                    topic's decodable samples that validate()
//                                                                    refuses (NaN, out-of-range fields; run id R,
//                                                                    so the run-id check is not what drops them);
//                                                                    never a valid sample. Then one line per topic,
//                                                                    "malformed <topic>: N samples written, M
//                                                                    readers matched at most" or "malformed
//                                                                    <topic>: writer refused by its own DDS stack",
//                                                                    and exit 0 (6: participant refused).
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
  // Bytes from the marker to the u32 length it precedes in the CDR stream (8 in FrequencyResponse:
  // frf_id, the boolean `measured` and its padding, then the length of `source`).
  std::uint32_t length_after_marker = 4;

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
        if (i + length_after_marker + 4 > p->length) break;
        std::memcpy(p->data + i + length_after_marker, &huge, 4);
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
  HostileWriter(int domain, const std::string& topic, const std::string& profile, const Properties& props = {})
      : participant_(make_participant(domain, props)), owns_participant_(true) {
    try {
      make_writer(topic, profile);
    } catch (...) {
      delete_participant(participant_);
      throw;
    }
  }
  // A writer on a participant the caller owns (and deletes after this writer): one participant for
  // several topics, as a real peer has. Fast DDS 2.9 can deadlock (PDP and WLP locks) when several
  // participants of one process discover each other and the run under load.
  HostileWriter(fdds::DomainParticipant* shared, const std::string& topic, const std::string& profile)
      : participant_(shared), owns_participant_(false) {
    make_writer(topic, profile);
  }
  ~HostileWriter() {
    if (owns_participant_) {
      delete_participant(participant_);
      return;
    }
    publisher_->delete_datawriter(writer_);
    participant_->delete_publisher(publisher_);
    participant_->delete_topic(topic_);
  }
  HostileWriter(const HostileWriter&) = delete;
  HostileWriter& operator=(const HostileWriter&) = delete;

  // Our participant profile with `props` (security) added; ParticipantRefused when its stack refuses it.
  static fdds::DomainParticipant* make_participant(int domain, const Properties& props) {
    auto* factory = fdds::DomainParticipantFactory::get_instance();
    fdds::DomainParticipantQos qos;  // the profiles file is loaded by the peer's FastDdsBus (or main)
    if (factory->get_participant_qos_from_profile("scantwin_participant", qos) != ReturnOk())
      throw std::runtime_error("hostile: no participant profile");
    qos.name("dds_test_peer_hostile");
    for (const auto& [k, v] : props) qos.properties().properties().emplace_back(k, v);
    fdds::DomainParticipant* p = factory->create_participant(domain, qos);
    if (p == nullptr) throw ParticipantRefused("hostile: create_participant failed");
    return p;
  }
  static void delete_participant(fdds::DomainParticipant* p) {
    p->delete_contained_entities();
    fdds::DomainParticipantFactory::get_instance()->delete_participant(p);
  }
  int matched_readers() const {
    fdds::PublicationMatchedStatus st;
    return writer_->get_publication_matched_status(st) == ReturnOk() ? st.current_count : 0;
  }
  // One write, without waiting for acknowledgments (nobody may ever match).
  bool write_now(typename PubSub::type& sample, const std::string& mode = "valid") {
    type_->mode = mode;
    return writer_->write(&sample);
  }
  void set_length_after_marker(std::uint32_t n) { type_->length_after_marker = n; }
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
  void make_writer(const std::string& topic, const std::string& profile) {
    type_ = new HostileType<PubSub>();
    fdds::TypeSupport ts(type_);
    if (ts.register_type(participant_) != ReturnOk()) throw std::runtime_error("hostile: register_type failed");
    topic_ = participant_->create_topic(topic, ts.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
    publisher_ = participant_->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
    if (topic_ == nullptr || publisher_ == nullptr) throw std::runtime_error("hostile: topic/publisher failed");
    writer_ = publisher_->create_datawriter_with_profile(topic_, profile);
    if (writer_ == nullptr) {
      participant_->delete_publisher(publisher_);
      participant_->delete_topic(topic_);
      throw WriterRefused("hostile: create_datawriter_with_profile failed");
    }
  }
  fdds::DomainParticipant* participant_ = nullptr;
  bool owns_participant_ = true;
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
  int period_ms = 200;  // malformed: between rounds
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
    {
      FilterSetMsg stages = testing::make_test_filter_set(7);
      to_idl(stages, d);
      d.axes()[0].alpha_stages().resize(kMaxCascadeStages + 1);  // 33 stages: past the IDL bound
      ok = w.write("valid", d) && ok;
      stages.axes[2].alpha_stages.back().alpha = std::nan("");   // a stage without a finite alpha
      to_idl(stages, d);
      ok = w.write("valid", d) && ok;
    }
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

// The DDS-Security properties of a raw participant with DIR's credentials of `identity` (none when
// `dir` is empty); without `access_control` its own stack does not check its permissions.
HostileWriter<scantwin::msg::FilterSetPubSubType>::Properties security_properties(const std::string& dir,
                                                                                 const std::string& identity,
                                                                                 bool access_control) {
  if (dir.empty()) return {};
  const std::string d = std::filesystem::absolute(dir).string();
  HostileWriter<scantwin::msg::FilterSetPubSubType>::Properties props = {
      {"dds.sec.auth.plugin", "builtin.PKI-DH"},
      {"dds.sec.auth.builtin.PKI-DH.identity_ca", "file://" + d + "/ca.pem"},
      {"dds.sec.auth.builtin.PKI-DH.identity_certificate", "file://" + d + "/" + identity + "/cert.pem"},
      {"dds.sec.auth.builtin.PKI-DH.private_key", "file://" + d + "/" + identity + "/key.pem"},
      {"dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC"}};
  if (access_control) {
    props.push_back({"dds.sec.access.plugin", "builtin.Access-Permissions"});
    props.push_back({"dds.sec.access.builtin.Access-Permissions.permissions_ca", "file://" + d + "/ca.pem"});
    props.push_back({"dds.sec.access.builtin.Access-Permissions.governance", "file://" + d + "/governance.p7s"});
    props.push_back({"dds.sec.access.builtin.Access-Permissions.permissions", "file://" + d + "/permissions.p7s"});
  }
  return props;
}

void load_our_profiles() {
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  factory->load_profiles();
  factory->load_XML_profiles_file(default_dds_profiles_file());
}

// The attack mode (see the header): filter sets at whoever matches, for duration_s.
int run_attack(const PeerOptions& o) {
  std::atomic<bool> stop{false};
  StopSignalWatcher signals;
  signals.on_stop([&] { stop.store(true); });
  load_our_profiles();
  const auto props = security_properties(o.security_dir, o.identity, !o.no_access_control);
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


// ---- the malformed mode (see the header) ------------------------------------------------------

// One topic's raw writer and what it sends each round: the hostile encodings of `marked` (its
// marker field set to kMarker) and the decodable samples validate() refuses.
class MalformedSource {
 public:
  virtual ~MalformedSource() = default;
  virtual std::uint64_t write_round() = 0;  // samples written
  virtual int matched_readers() const = 0;
};

template <class PubSub>
class MalformedTopic final : public MalformedSource {
 public:
  using Idl = typename PubSub::type;
  MalformedTopic(fdds::DomainParticipant* participant, const char* topic, const char* profile, Idl marked,
                 std::vector<Idl> refused_by_validate, std::uint32_t length_after_marker, bool has_length)
      : w_(participant, topic, profile), marked_(std::move(marked)), refused_(std::move(refused_by_validate)) {
    w_.set_length_after_marker(length_after_marker);
    for (const auto& m : kHostileEncodings)
      if (has_length || m != "huge-length") modes_.push_back(m);
  }
  std::uint64_t write_round() override {
    std::uint64_t n = 0;
    for (const auto& m : modes_) n += w_.write_now(marked_, m) ? 1 : 0;
    for (auto& r : refused_) n += w_.write_now(r) ? 1 : 0;
    return n;
  }
  int matched_readers() const override { return w_.matched_readers(); }

 private:
  HostileWriter<PubSub> w_;
  Idl marked_;
  std::vector<Idl> refused_;
  std::vector<std::string> modes_;
};

template <class PubSub, class Msg>
typename PubSub::type idl_of(const Msg& m, std::uint64_t run_id) {
  typename PubSub::type d;
  to_idl(m, d);
  d.run_id(run_id);
  return d;
}


// The topic's writer, or nullptr when its own DDS stack refused it (no permission); `why` then says so.
template <class PubSub, class Msg>
std::unique_ptr<MalformedSource> malformed_topic(fdds::DomainParticipant* participant, const Topic<Msg>& topic,
                                                 typename PubSub::type marked, std::vector<typename PubSub::type> r,
                                                 std::uint32_t length_after_marker = 4, bool has_length = true) {
  try {
    return std::make_unique<MalformedTopic<PubSub>>(participant, topic.name, topic.qos_profile, std::move(marked), std::move(r), length_after_marker,
                                                    has_length);
  } catch (const WriterRefused&) {
    return nullptr;
  }
}

int run_malformed(const PeerOptions& o) {
  std::atomic<bool> stop{false};
  StopSignalWatcher signals;
  signals.on_stop([&] { stop.store(true); });
  load_our_profiles();
  const auto props = security_properties(o.security_dir, o.identity, !o.no_access_control);
  const double nan = std::nan("");
  using Raw = HostileWriter<scantwin::msg::FilterSetPubSubType>;
  std::unique_ptr<fdds::DomainParticipant, void (*)(fdds::DomainParticipant*)> owner(nullptr, &Raw::delete_participant);
  std::vector<std::pair<std::string, std::unique_ptr<MalformedSource>>> sources;  // destroyed before `owner`
  try {
    owner.reset(Raw::make_participant(o.domain, props));
    fdds::DomainParticipant* participant = owner.get();
    namespace m = scantwin::msg;
    {  // frf: NaN in P, freq_hz not increasing (the generated type directly: its to_idl is the bus's own)
      auto frf = [&](std::uint32_t id) {
        const FrequencyResponseMsg t = testing::make_test_frf(id, 10);
        m::FrequencyResponse d;
        d.run_id(o.run_id);
        d.frf_id(id);
        d.source("dds_test_peer_malformed");
        d.freq_hz(t.freq_hz);
        d.plant_re(t.plant_re);
        d.plant_im(t.plant_im);
        d.controller_re(t.controller_re);
        d.controller_im(t.controller_im);
        return d;
      };
      m::FrequencyResponse a = frf(3), b = frf(3);
      a.plant_re()[5] = nan;
      b.freq_hz()[3] = b.freq_hz()[2];
      sources.emplace_back(topics::frf.name, malformed_topic<m::FrequencyResponsePubSubType>(participant, topics::frf, frf(kMarker), {a, b}, 8));
    }
    {  // errors: region 5 of 4, a NaN sample, a chunk longer than its region
      ErrorChunkMsg marked = testing::make_test_chunk(7, 10), a = marked, b = marked, c = marked;
      marked.design_id = kMarker;
      a.region = 5;
      b.samples[3] = nan;
      c.region_samples = 5;
      sources.emplace_back(topics::errors.name, malformed_topic<m::ErrorChunkPubSubType>(participant, topics::errors, idl_of<m::ErrorChunkPubSubType>(marked, o.run_id),
                                                                                         {idl_of<m::ErrorChunkPubSubType>(a, o.run_id), idl_of<m::ErrorChunkPubSubType>(b, o.run_id),
                                                                                          idl_of<m::ErrorChunkPubSubType>(c, o.run_id)}));
    }
    {  // filters: 17 peak filters on one axis (past the IDL bound)
      FilterSetMsg a = testing::make_test_filter_set(7);
      a.axes[1].filters.assign(kMaxFiltersPerAxis, scantwin::PeakFilter{100.0, 0.5, 0.1});
      auto d = idl_of<m::FilterSetPubSubType>(a, o.run_id);
      d.axes()[1].filters().push_back(d.axes()[1].filters().back());  // 17
      sources.emplace_back(topics::filters.name, malformed_topic<m::FilterSetPubSubType>(participant, topics::filters, idl_of<m::FilterSetPubSubType>(testing::make_test_filter_set(kMarker), o.run_id), {d}));
    }
    {  // rms: no sequence or string (no huge-length); a NaN RMS is data (validate() takes every report)
      m::RmsReport marked;
      marked.run_id(o.run_id);
      marked.scan_id(1);
      marked.design_id(kMarker);
      m::RmsReport a = marked;
      a.rms()[2] = nan;
      sources.emplace_back(topics::rms.name, malformed_topic<m::RmsReportPubSubType>(participant, topics::rms, marked, {a}, 4, false));
    }
    {  // status: an unknown process state, an unknown event
      m::Status marked;
      marked.run_id(o.run_id);
      marked.process("dds_test_peer_malformed");
      marked.state(m::STATE_RUNNING);
      marked.event(m::EVENT_INFO);
      marked.design_id(kMarker);  // precedes `text`
      marked.text("malformed");
      m::Status a = marked, b = marked;
      a.state(static_cast<m::ProcessState>(99));
      b.event(static_cast<m::StatusEvent>(77));
      sources.emplace_back(topics::status.name, malformed_topic<m::StatusPubSubType>(participant, topics::status, marked, {a, b}));
    }
    {  // design_requests: axis 9, NaN omega
      m::DesignRequest marked;
      marked.run_id(o.run_id);
      marked.request_id(kMarker);  // precedes `requester`
      marked.requester("dds_test_peer_malformed");
      marked.axis(-1);
      marked.reason("malformed");
      m::DesignRequest a = marked, b = marked;
      a.request_id(1);
      a.axis(9);
      b.request_id(2);
      b.omega_rad_s(nan);
      sources.emplace_back(topics::design_requests.name, malformed_topic<m::DesignRequestPubSubType>(participant, topics::design_requests, marked, {a, b}));
    }
  } catch (const ParticipantRefused& e) {
    std::printf("malformed: own participant refused by its DDS stack (%s)\n", e.what());
    return 6;
  }
  std::vector<std::uint64_t> written(sources.size(), 0);
  std::vector<int> matched(sources.size(), 0);
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(o.duration_s);
  while (!stop.load() && std::chrono::steady_clock::now() < end) {
    for (std::size_t i = 0; i < sources.size(); ++i) {
      if (sources[i].second == nullptr) continue;
      written[i] += sources[i].second->write_round();
      matched[i] = std::max(matched[i], sources[i].second->matched_readers());
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(o.period_ms));
  }
  for (std::size_t i = 0; i < sources.size(); ++i) {
    if (sources[i].second == nullptr) {
      std::printf("malformed %s: writer refused by its own DDS stack\n", sources[i].first.c_str());
    } else {
      std::printf("malformed %s: %llu samples written, %d readers matched at most\n", sources[i].first.c_str(),
                  static_cast<unsigned long long>(written[i]), matched[i]);
    }
  }
  std::fflush(stdout);
  signals.on_stop(nullptr);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  PeerOptions o;
  CLI::App app{"ScanTwin DDS test peer"};
  app.add_option("mode", o.mode, "errors | latched | hold | reader | hostile | attack | malformed")
      ->required()
      ->check(CLI::IsMember({"errors", "latched", "hold", "reader", "hostile", "attack", "malformed"}));
  app.add_option("--security", o.security_dir, "attack, malformed: PKI folder of the credentials");
  app.add_option("--identity", o.identity, "attack, malformed: identity sub-folder of --security (cert.pem, key.pem)");
  app.add_flag("--no-access-control", o.no_access_control, "attack, malformed: without its own access-control plugin");
  app.add_option("--duration", o.duration_s, "attack, malformed: seconds");
  app.add_option("--period-ms", o.period_ms, "malformed: ms between rounds")->check(CLI::PositiveNumber);
  app.add_option("--run-id", o.run_id, "attack, malformed: run id written into the samples");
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
  if (o.mode == "malformed") return run_malformed(o);
  return run_application("dds_test_peer", [&] { return std::make_unique<Peer>(o); });
}
