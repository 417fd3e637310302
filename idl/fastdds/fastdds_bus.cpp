// Fast DDS 2.9 implementation of the message bus (idl/bus.h).
// The only hand-written translation unit that includes Fast DDS headers.
#include "idl/fastdds/fastdds_bus.h"
#include "idl/app/data_dirs.h"
#include "idl/fastdds/idl_convert.h"
#include "idl/notifier.h"

#include <algorithm>
#include <atomic>
#include <deque>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <set>
#include <sstream>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include "idl/security_policy.h"
#include "scantwin_msgsPubSubTypes.h"

namespace scantwin::net {

// NB: not `namespace dds = ...`: the Fast DDS headers declare a global namespace `dds`.
namespace fdds = eprosima::fastdds::dds;
using eprosima::fastrtps::types::ReturnCode_t;

// Looked up at run time (idl/app/data_dirs.h): $SCANTWIN_DDS_PROFILES, $SCANTWIN_DATA_DIR, the
// installed share/scantwin next to the executable, then this build's source tree. "" when none is
// found: the bus then says where it looked (default_dds_profiles_lookup_error()).
std::string default_dds_profiles_file() {
  try {
    return app::find_dds_profiles(SCANTWIN_DDS_PROFILES_FILE, SCANTWIN_BUILD_TREE);
  } catch (const std::exception&) {
    return "";
  }
}

std::string default_dds_profiles_lookup_error() {
  try {
    app::find_dds_profiles(SCANTWIN_DDS_PROFILES_FILE, SCANTWIN_BUILD_TREE);
    return "";
  } catch (const std::exception& e) {
    return e.what();
  }
}

void FastDdsBusOptions::validate() const {
  if (domain_id < 0 || domain_id > 232)
    throw std::invalid_argument("DDS domain id " + std::to_string(domain_id) +
                                " out of range 0..232");
  if (profiles_file.empty()) throw std::invalid_argument("DDS profiles file: empty path");
  if (participant_profile.empty()) throw std::invalid_argument("DDS participant profile: empty name");
  if (security.enabled() && !is_security_role(security.role))
    throw std::invalid_argument("DDS security: unknown role '" + security.role +
                                "' (stage_sim, designer, monitor or request)");
}

namespace {

// ---- message <-> generated type ---------------------------------------------------------

// Each message's generated type (to_idl / from_idl below convert) and its TypeSupport.
template <class Msg>
struct IdlOf;
template <> struct IdlOf<ErrorChunkMsg> { using Idl = msg::ErrorChunk; using PubSub = msg::ErrorChunkPubSubType; };
template <> struct IdlOf<FrequencyResponseMsg> { using Idl = msg::FrequencyResponse; using PubSub = msg::FrequencyResponsePubSubType; };
template <> struct IdlOf<FilterSetMsg> { using Idl = msg::FilterSet; using PubSub = msg::FilterSetPubSubType; };
template <> struct IdlOf<RmsReportMsg> { using Idl = msg::RmsReport; using PubSub = msg::RmsReportPubSubType; };
template <> struct IdlOf<StatusMsg> { using Idl = msg::Status; using PubSub = msg::StatusPubSubType; };
template <> struct IdlOf<DesignRequestMsg> { using Idl = msg::DesignRequest; using PubSub = msg::DesignRequestPubSubType; };

}  // namespace

// Declared in idl/fastdds/idl_convert.h (the hostile test peer encodes valid samples with them).
void to_idl(const ErrorChunkMsg& m, msg::ErrorChunk& d) {
  if (m.samples.size() % kNumAxes != 0 || m.samples.size() > kNumAxes * kMaxChunkSamples)
    throw std::invalid_argument("error chunk: " + std::to_string(m.samples.size()) +
                                " values is not a multiple of 6 or exceeds 6 x " +
                                std::to_string(kMaxChunkSamples));
  d.sequence_number(m.sequence_number);
  d.scan_id(m.scan_id);
  d.region(m.region);
  d.regions_in_scan(m.regions_in_scan);
  d.first_sample(m.first_sample);
  d.region_samples(m.region_samples);
  d.sample_period_s(m.sample_period_s);
  d.design_id(m.design_id);
  d.samples() = m.samples;
}
namespace {

// The reader's own scratch sample: its 48 KB payload is moved out, not copied (the next
// take_next_sample() deserializes into a fresh buffer anyway).
void from_idl(msg::ErrorChunk&& d, ErrorChunkMsg& m) {
  m.sequence_number = d.sequence_number();
  m.scan_id = d.scan_id();
  m.region = d.region();
  m.regions_in_scan = d.regions_in_scan();
  m.first_sample = d.first_sample();
  m.region_samples = d.region_samples();
  m.sample_period_s = d.sample_period_s();
  m.design_id = d.design_id();
  m.samples = std::move(d.samples());
}

void to_idl(const FrequencyResponseMsg& m, msg::FrequencyResponse& d) {
  d.frf_id(m.frf_id);
  d.measured(m.measured);
  d.source(m.source);
  d.freq_hz(m.freq_hz);
  d.plant_re(m.plant_re);
  d.plant_im(m.plant_im);
  d.coherence(m.coherence);
  d.controller_re(m.controller_re);
  d.controller_im(m.controller_im);
}
void from_idl(const msg::FrequencyResponse& d, FrequencyResponseMsg& m) {
  m.frf_id = d.frf_id();
  m.measured = d.measured();
  m.source = d.source();
  m.freq_hz = d.freq_hz();
  m.plant_re = d.plant_re();
  m.plant_im = d.plant_im();
  m.coherence = d.coherence();
  m.controller_re = d.controller_re();
  m.controller_im = d.controller_im();
}

}  // namespace

void to_idl(const FilterSetMsg& m, msg::FilterSet& d) {
  d.design_id(m.design_id);
  d.designer(m.designer);
  d.frf_id(m.frf_id);
  d.based_on_scan(m.based_on_scan);
  for (int l = 0; l < kNumAxes; ++l) {
    const AxisFiltersMsg& a = m.axes[l];
    if (a.filters.size() > kMaxFiltersPerAxis)
      throw std::invalid_argument("filter set: more than " + std::to_string(kMaxFiltersPerAxis) +
                                  " peak filters on axis " + axis_name(l));
    msg::AxisFilters& o = d.axes()[l];
    o.filters().resize(a.filters.size());
    for (std::size_t i = 0; i < a.filters.size(); ++i) {
      o.filters()[i].omega_rad_s(a.filters[i].omega_rad_s);
      o.filters()[i].rho(a.filters[i].rho);
      o.filters()[i].eta(a.filters[i].eta);
    }
    o.compensator().clear();
    if (a.compensator) {
      msg::LeadLag c;
      c.kind(static_cast<msg::CompensatorKind>(a.compensator->kind));
      c.w_z_rad_s(a.compensator->w_z_rad_s);
      c.w_p_rad_s(a.compensator->w_p_rad_s);
      o.compensator().push_back(c);
    }
    o.alpha(a.alpha);
    if (a.alpha_stages.size() > kMaxCascadeStages)
      throw std::invalid_argument("filter set: more than " + std::to_string(kMaxCascadeStages) +
                                  " cascade stages on axis " + axis_name(l));
    o.alpha_stages().resize(a.alpha_stages.size());
    for (std::size_t k = 0; k < a.alpha_stages.size(); ++k) {
      o.alpha_stages()[k].what(a.alpha_stages[k].what);
      o.alpha_stages()[k].sections(a.alpha_stages[k].sections);
      o.alpha_stages()[k].alpha(a.alpha_stages[k].alpha);
    }
    o.predicted_rms_without(a.predicted_rms_without);
    o.predicted_rms_with(a.predicted_rms_with);
  }
}
namespace {

void from_idl(const msg::FilterSet& d, FilterSetMsg& m) {
  m.design_id = d.design_id();
  m.designer = d.designer();
  m.frf_id = d.frf_id();
  m.based_on_scan = d.based_on_scan();
  for (int l = 0; l < kNumAxes; ++l) {
    const msg::AxisFilters& a = d.axes()[l];
    AxisFiltersMsg& o = m.axes[l];
    o.filters.resize(a.filters().size());
    for (std::size_t i = 0; i < a.filters().size(); ++i)
      o.filters[i] = PeakFilter{a.filters()[i].omega_rad_s(), a.filters()[i].rho(),
                                      a.filters()[i].eta()};
    o.compensator.reset();  // an unknown kind stays as received: validate() drops the sample
    if (a.compensator().size() > 1)
      throw std::invalid_argument("filter set: " + std::to_string(a.compensator().size()) + " compensators on axis " +
                                  axis_name(l) + " (at most 1)");
    if (!a.compensator().empty())
      o.compensator = LeadLag{static_cast<LeadLagKind>(a.compensator()[0].kind()), a.compensator()[0].w_z_rad_s(),
                              a.compensator()[0].w_p_rad_s()};
    o.alpha = a.alpha();
    o.alpha_stages.resize(a.alpha_stages().size());  // validate() checks the IDL bound (32) and each stage
    for (std::size_t k = 0; k < a.alpha_stages().size(); ++k)
      o.alpha_stages[k] = CascadeStageMsg{a.alpha_stages()[k].what(), a.alpha_stages()[k].sections(),
                                          a.alpha_stages()[k].alpha()};
    o.predicted_rms_without = a.predicted_rms_without();
    o.predicted_rms_with = a.predicted_rms_with();
  }
}

void to_idl(const RmsReportMsg& m, msg::RmsReport& d) {
  d.scan_id(m.scan_id);
  d.region(m.region);
  d.design_id(m.design_id);
  d.samples(m.samples);
  for (int l = 0; l < kNumAxes; ++l) d.rms()[l] = m.rms[l];
}
void from_idl(const msg::RmsReport& d, RmsReportMsg& m) {
  m.scan_id = d.scan_id();
  m.region = d.region();
  m.design_id = d.design_id();
  m.samples = d.samples();
  for (int l = 0; l < kNumAxes; ++l) m.rms[l] = d.rms()[l];
}

void to_idl(const StatusMsg& m, msg::Status& d) {
  d.process(m.process);
  d.pid(m.pid);
  d.sequence_number(m.sequence_number);
  d.state(static_cast<msg::ProcessState>(m.state));
  d.event(static_cast<msg::StatusEvent>(m.event));
  d.scan_id(m.scan_id);
  d.design_id(m.design_id);
  d.text(m.text);
}
void from_idl(const msg::Status& d, StatusMsg& m) {
  m.process = d.process();
  m.pid = d.pid();
  m.sequence_number = d.sequence_number();
  m.state = static_cast<ProcessState>(d.state());
  m.event = static_cast<StatusEvent>(d.event());
  m.scan_id = d.scan_id();
  m.design_id = d.design_id();
  m.text = d.text();
}

void to_idl(const DesignRequestMsg& m, msg::DesignRequest& d) {
  d.request_id(m.request_id);
  d.requester(m.requester);
  d.axis(m.axis);
  d.omega_rad_s(m.omega_rad_s);
  d.reason(m.reason);
}
void from_idl(const msg::DesignRequest& d, DesignRequestMsg& m) {
  m.request_id = d.request_id();
  m.requester = d.requester();
  m.axis = d.axis();
  m.omega_rad_s = d.omega_rad_s();
  m.reason = d.reason();
}

// ---- the guard around every received sample ---------------------------------------------

// Where the generated deserializer's failures of the current thread's take go: set by
// DdsReader::on_data_available around take_next_sample (which deserializes on the calling
// thread), so each failure is counted on the reader that took it.
struct DecodeFailures {
  std::size_t count = 0;
  std::string last;
};
thread_local DecodeFailures* t_decode_failures = nullptr;

void note_decode_failure(std::string why) {
  if (t_decode_failures == nullptr) return;
  ++t_decode_failures->count;
  t_decode_failures->last = std::move(why);
}

// The generated type with a deserialize() that never throws: the generated one catches only
// fastcdr's NotEnoughMemoryException, so a wrong encapsulation (BadParamException), bad_alloc
// on a huge length, or anything else escaped take_next_sample() and terminated the process.
// Returning false makes Fast DDS 2.9 drop the sample from the reader's history and go on with
// the next one, so taking terminates; an exception instead leaves the sample in the history and
// every later take throws on it again, so the valid samples behind it never arrive (both seen
// by DdsHostilePeer in tests/idl/fastdds).
template <class PubSub>
class GuardedType final : public PubSub {
 public:
  bool deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* payload, void* data) override {
    try {
      if (PubSub::deserialize(payload, data)) return true;
      note_decode_failure("undecodable payload (" + std::to_string(payload->length) +
                          " bytes): shorter than its content");
    } catch (const std::exception& e) {
      note_decode_failure("undecodable payload (" + std::to_string(payload->length) + " bytes): " + e.what());
    } catch (...) {
      note_decode_failure("undecodable payload (" + std::to_string(payload->length) + " bytes)");
    }
    return false;
  }
};

// ---- participant-wide state ------------------------------------------------------------

// The remote participants this one discovered, by GUID prefix: the certificate subject of their
// identity (the IdentityToken's dds.cert.sn, which PKI-DH binds to the GUID prefix: the prefix is
// derived from the subject's hash and checked in the handshake) and whether they passed
// authentication. Only participants that passed it are ever matched under our governance
// (allow_unauthenticated_participants false), and the access-control plugin matches a writer only
// if the participant's verified certificate has a grant to publish on its topic.
class Identities final : public fdds::DomainParticipantListener {
 public:
  Identities(bool secure, std::string name) : secure_(secure), name_(std::move(name)) {}
  void set_own(const eprosima::fastrtps::rtps::GuidPrefix_t& p, std::string subject) {
    std::lock_guard<std::mutex> lk(m_);
    own_ = p;
    own_subject_ = std::move(subject);
  }
  // The name participant `p` announced ("" while not discovered; our own: ours).
  std::string name_of(const eprosima::fastrtps::rtps::GuidPrefix_t& p) const {
    std::lock_guard<std::mutex> lk(m_);
    if (p == own_) return own_name_;
    const auto it = names_.find(key(p));
    return it == names_.end() ? std::string() : it->second;
  }
  void set_own_name(std::string n) {
    std::lock_guard<std::mutex> lk(m_);
    own_name_ = std::move(n);
  }
  SampleSender sender_of(const eprosima::fastrtps::rtps::GuidPrefix_t& p) const {
    SampleSender s;
    s.secure = secure_;
    if (!secure_) return s;
    std::lock_guard<std::mutex> lk(m_);
    if (p == own_) {
      s.authenticated = true;
      s.subject = own_subject_;
      return s;
    }
    auto it = subjects_.find(key(p));
    if (it == subjects_.end() || authenticated_.count(key(p)) == 0) return s;
    s.authenticated = true;
    s.subject = it->second;
    return s;
  }

 private:
  static std::string key(const eprosima::fastrtps::rtps::GuidPrefix_t& p) {
    return std::string(reinterpret_cast<const char*>(p.value), sizeof p.value);
  }
  void on_participant_discovery(fdds::DomainParticipant*, eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) override {
    using St = eprosima::fastrtps::rtps::ParticipantDiscoveryInfo;
    const std::string k = key(info.info.m_guid.guidPrefix);
    std::lock_guard<std::mutex> lk(m_);
    if (info.status == St::REMOVED_PARTICIPANT || info.status == St::DROPPED_PARTICIPANT) {
      subjects_.erase(k);
      authenticated_.erase(k);
      names_.erase(k);
      return;
    }
    for (const auto& p : info.info.identity_token_.properties())
      if (p.name() == "dds.cert.sn") subjects_[k] = p.value();
    names_[k] = info.info.m_participantName.to_string();
  }
  void onParticipantAuthentication(fdds::DomainParticipant*,
                                   eprosima::fastrtps::rtps::ParticipantAuthenticationInfo&& info) override {
    using St = eprosima::fastrtps::rtps::ParticipantAuthenticationInfo;
    std::lock_guard<std::mutex> lk(m_);
    const std::string k = key(info.guid.guidPrefix);
    if (info.status == St::AUTHORIZED_PARTICIPANT) {
      authenticated_.insert(k);
      return;
    }
    authenticated_.erase(k);
    // The process's log keeps every refusal (Fast DDS gives no reason beyond the status; its own
    // SECURITY log lines, when it writes any, precede this one).
    std::ostringstream g;
    g << info.guid.guidPrefix;
    const auto n = names_.find(k);
    const auto sn = subjects_.find(k);
    std::fprintf(stderr, "%s: DDS-Security: refused participant %s%s%s: authentication failed\n", name_.c_str(),
                 g.str().c_str(), n != names_.end() ? (" '" + n->second + "'").c_str() : "",
                 sn != subjects_.end() ? (" claiming identity '" + sn->second + "'").c_str() : "");
  }

  const bool secure_;
  const std::string name_;
  mutable std::mutex m_;
  std::map<std::string, std::string> names_;
  eprosima::fastrtps::rtps::GuidPrefix_t own_;
  std::string own_subject_;
  std::string own_name_;
  std::map<std::string, std::string> subjects_;
  std::set<std::string> authenticated_;
};

// Messages that carry who sent them (filled in here from the writer's authentication, never from
// the sample): FilterSetMsg::sender.
template <class Msg, class = void>
struct HasSender : std::false_type {};
template <class Msg>
struct HasSender<Msg, std::void_t<decltype(std::declval<Msg&>().sender)>> : std::true_type {};

// Every writer and reader states XCDR1 (PLAIN_CDR) explicitly: Fast DDS 2.9's XML profiles have
// no element for DataRepresentationQosPolicy (idl/scantwin_msgs.idl: the wire format).
void set_xcdr1(fdds::DataRepresentationQosPolicy& representation) {
  representation.m_value.clear();
  representation.m_value.push_back(fdds::XCDR_DATA_REPRESENTATION);
}

// Owns the participant and everything in it; writers/readers hold a shared_ptr, so the
// Bus and its endpoints may be destroyed in any order.
struct Core {
  Core(bool secure, std::uint64_t run, std::string name) : identities(secure, std::move(name)), run_id(run) {}
  Identities identities;  // the participant's listener: declared first, destroyed after the participant
  const std::uint64_t run_id;
  fdds::DomainParticipant* participant = nullptr;
  fdds::Publisher* publisher = nullptr;
  fdds::Subscriber* subscriber = nullptr;
  std::mutex topics_mutex;
  std::map<std::string, fdds::Topic*> topics;
  Notifier notifier;

  ~Core() {
    if (participant != nullptr) {
      participant->delete_contained_entities();
      fdds::DomainParticipantFactory::get_instance()->delete_participant(participant);
    }
  }

  // One Topic per name; registers the type on first use.
  template <class PubSubType>
  fdds::Topic* topic(const std::string& name) {
    std::lock_guard<std::mutex> lk(topics_mutex);
    auto it = topics.find(name);
    if (it != topics.end()) return it->second;
    fdds::TypeSupport type(new GuardedType<PubSubType>());
    if (type.register_type(participant) != ReturnCode_t::RETCODE_OK)
      throw DdsSetupError("DDS: register_type(" + type.get_type_name() + ") failed");
    fdds::Topic* t = participant->create_topic(name, type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
    if (t == nullptr) throw DdsSetupError("DDS: create_topic(" + name + ") failed");
    topics.emplace(name, t);
    return t;
  }
};

template <class Msg, class Idl>
class DdsWriter final : public Writer<Msg>, private fdds::DataWriterListener {
 public:
  DdsWriter(std::shared_ptr<Core> core, fdds::Topic* topic, const std::string& profile)
      : core_(std::move(core)) {
    fdds::DataWriterQos qos;
    if (core_->publisher->get_datawriter_qos_from_profile(profile, qos) != ReturnCode_t::RETCODE_OK)
      throw DdsSetupError("DDS: data_writer profile '" + profile + "' missing from the profiles file");
    set_xcdr1(qos.representation());
    // The matched readers' GUIDs (on_publication_matched): their participants' names give readiness by role.
    writer_ = core_->publisher->create_datawriter(topic, qos, this, fdds::StatusMask::publication_matched());
    if (writer_ == nullptr)
      throw DdsSetupError("DDS: create_datawriter(" + topic->get_name() + ", profile " + profile +
                          ") failed (under DDS-Security: this identity may not publish on the topic)");
  }
  ~DdsWriter() override {
    writer_->set_listener(nullptr);  // no callback into a half-destroyed writer
    core_->publisher->delete_datawriter(writer_);
  }

  void write(const Msg& m) override {
    to_idl(m, sample_);
    sample_.run_id(core_->run_id);
    if (!writer_->write(&sample_))
      throw std::runtime_error("DDS: write on " + writer_->get_topic()->get_name() +
                               " failed (history full past max_blocking_time?)");
  }
  int matched_readers() const override {
    fdds::PublicationMatchedStatus st;
    if (writer_->get_publication_matched_status(st) != ReturnCode_t::RETCODE_OK) return 0;
    return st.current_count;
  }
  std::vector<std::string> matched_reader_participants() const override {
    std::vector<eprosima::fastrtps::rtps::GuidPrefix_t> prefixes;
    {
      std::lock_guard<std::mutex> lk(matched_m_);
      for (const auto& g : matched_) prefixes.push_back(g.guidPrefix);
    }
    std::vector<std::string> names;
    for (const auto& p : prefixes) names.push_back(core_->identities.name_of(p));
    std::sort(names.begin(), names.end());
    return names;
  }
  bool wait_for_acknowledgments(std::chrono::milliseconds timeout) override {
    const auto ms = timeout.count();
    const eprosima::fastrtps::Duration_t d(static_cast<int32_t>(ms / 1000),
                             static_cast<uint32_t>((ms % 1000) * 1000000));
    return writer_->wait_for_acknowledgments(d) == ReturnCode_t::RETCODE_OK;
  }

 private:
  void on_publication_matched(fdds::DataWriter*, const fdds::PublicationMatchedStatus& s) override {
    const auto guid = eprosima::fastrtps::rtps::iHandle2GUID(s.last_subscription_handle);
    {
      std::lock_guard<std::mutex> lk(matched_m_);
      if (s.current_count_change > 0) matched_.insert(guid);
      if (s.current_count_change < 0) matched_.erase(guid);
    }
    core_->notifier.notify();
  }

  std::shared_ptr<Core> core_;
  fdds::DataWriter* writer_ = nullptr;
  Idl sample_;  // reused: no allocation per write once sized
  mutable std::mutex matched_m_;
  std::set<eprosima::fastrtps::rtps::GUID_t> matched_;  // the matched readers (Fast DDS listener thread)
};

template <class Msg, class Idl>
class DdsReader final : public Reader<Msg>, private fdds::DataReaderListener {
 public:
  DdsReader(std::shared_ptr<Core> core, fdds::Topic* topic, const std::string& profile)
      : core_(std::move(core)), topic_name_(topic->get_name()) {
    // Only the statuses we use: a mask with everything would also route data_on_readers.
    fdds::StatusMask mask = fdds::StatusMask::data_available();
    mask << fdds::StatusMask::subscription_matched() << fdds::StatusMask::liveliness_changed()
         << fdds::StatusMask::sample_lost();
    fdds::DataReaderQos qos;
    if (core_->subscriber->get_datareader_qos_from_profile(profile, qos) != ReturnCode_t::RETCODE_OK)
      throw DdsSetupError("DDS: data_reader profile '" + profile + "' missing from the profiles file");
    set_xcdr1(qos.type_consistency().representation);
    reader_ = core_->subscriber->create_datareader(topic, qos, this, mask);
    if (reader_ == nullptr)
      throw DdsSetupError("DDS: create_datareader(" + topic->get_name() + ", profile " + profile +
                          ") failed (under DDS-Security: this identity may not subscribe to the topic)");
  }
  ~DdsReader() override {
    reader_->set_listener(nullptr);
    core_->subscriber->delete_datareader(reader_);
  }

  bool take(Msg& out) override {
    std::lock_guard<std::mutex> lk(m_);
    if (queue_.empty()) return false;
    out = std::move(queue_.front());
    queue_.pop_front();
    return true;
  }
  int matched_writers() const override { return matched_.load(); }
  int alive_writers() const override { return alive_.load(); }
  std::size_t lost_samples() const override { return lost_.load(); }
  std::size_t rejected_samples() const override { return rejected_.load(); }
  std::string last_rejection() const override {
    std::lock_guard<std::mutex> lk(m_);
    return last_rejection_;
  }

 private:
  // Drains the middleware's history into the unbounded queue at once, so a deep burst
  // never overflows the reader's KEEP_LAST history. Every sample is decoded and checked
  // inside the guard: a bad one is counted and dropped, never thrown into Fast DDS's thread.
  void on_data_available(fdds::DataReader* reader) override {
    fdds::SampleInfo info;
    bool any = false;
    DecodeFailures failures;
    t_decode_failures = &failures;
    for (;;) {
      ReturnCode_t rc = ReturnCode_t::RETCODE_ERROR;
      try {
        rc = reader->take_next_sample(&scratch_, &info);
      } catch (const std::exception& e) {  // not expected (GuardedType catches), but never fatal
        reject(std::string("take_next_sample threw: ") + e.what());
        break;  // the sample may still be in the history: retrying could spin
      } catch (...) {
        reject("take_next_sample threw");
        break;
      }
      if (failures.count > 0) {
        for (std::size_t i = 0; i < failures.count; ++i) reject(failures.last);
        failures = DecodeFailures{};
      }
      if (rc != ReturnCode_t::RETCODE_OK) break;
      if (!info.valid_data) continue;
      if (scratch_.run_id() != core_->run_id) {  // another run on this domain: never ours
        reject("sample of run " + std::to_string(scratch_.run_id()) + ", this run is " +
               std::to_string(core_->run_id));
        continue;
      }
      Msg m;
      if constexpr (HasSender<Msg>::value) m.sender = core_->identities.sender_of(info.sample_identity.writer_guid().guidPrefix);
      try {
        from_idl(std::move(scratch_), m);  // the ErrorChunk overload moves its payload; others copy
        validate(m);
      } catch (const std::exception& e) {
        reject(e.what());
        scratch_ = Idl{};  // a moved-from or oversized scratch is not reused
        continue;
      }
      std::lock_guard<std::mutex> lk(m_);
      queue_.push_back(std::move(m));
      any = true;
    }
    t_decode_failures = nullptr;
    if (any) core_->notifier.notify();
  }
  void reject(std::string why) {
    {
      std::lock_guard<std::mutex> lk(m_);
      last_rejection_ = topic_name_ + ": " + why;
    }
    rejected_.fetch_add(1);
  }
  void on_subscription_matched(fdds::DataReader*, const fdds::SubscriptionMatchedStatus& s) override {
    matched_.store(s.current_count);
    core_->notifier.notify();
  }
  void on_liveliness_changed(fdds::DataReader*, const fdds::LivelinessChangedStatus& s) override {
    alive_.store(s.alive_count);
    core_->notifier.notify();
  }
  void on_sample_lost(fdds::DataReader*, const fdds::SampleLostStatus& s) override {
    lost_.store(static_cast<std::size_t>(s.total_count));
  }

  std::shared_ptr<Core> core_;
  std::string topic_name_;
  fdds::DataReader* reader_ = nullptr;
  Idl scratch_;  // only touched by the listener thread
  mutable std::mutex m_;
  std::deque<Msg> queue_;
  std::string last_rejection_;
  std::atomic<std::size_t> rejected_{0};
  std::atomic<int> matched_{0};
  std::atomic<int> alive_{0};
  std::atomic<std::size_t> lost_{0};
};

// Fast DDS keeps parsed profiles process-wide; parsing the same file twice reports
// duplicate profiles, so each path is loaded once per process.
ReturnCode_t load_profiles_once(const std::string& path) {
  static std::mutex m;
  static std::set<std::string> loaded;
  std::lock_guard<std::mutex> lk(m);
  if (loaded.count(path) != 0) return ReturnCode_t::RETCODE_OK;
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  if (factory->load_profiles() != ReturnCode_t::RETCODE_OK)
    throw DdsSetupError("DDS: DomainParticipantFactory::load_profiles() failed");
  const ReturnCode_t rc = factory->load_XML_profiles_file(path);
  if (rc == ReturnCode_t::RETCODE_OK) loaded.insert(path);
  return rc;
}

// The first line of a PEM certificate's subject is not parsed here (no openssl in this layer): the
// own subject is what the permissions document grants, read from DIR/<role>/subject.txt, which
// `twin security init` writes next to the certificate (openssl x509 -subject -nameopt RFC2253).
std::string read_first_line(const std::string& path) {
  std::ifstream f(path);
  std::string line;
  std::getline(f, line);
  return line;
}

// The builtin plugins and the run's files (idl/security_policy.h security_files()); returns the
// identity's subject. Throws DdsSetupError naming a missing file.
std::string set_security_properties(const DdsSecurity& sec, fdds::DomainParticipantQos& qos) {
  const std::string dir = std::filesystem::absolute(sec.dir).string();  // Fast DDS wants file: URIs
  const SecurityFiles f = security_files(dir, sec.role);
  for (const std::string* p : {&f.ca, &f.governance, &f.permissions, &f.cert, &f.key})
    if (!std::ifstream(*p).good())
      throw DdsSetupError("DDS security: cannot read " + *p + " (make the folder with `twin security init " +
                          sec.dir + "`)");
  auto& props = qos.properties().properties();
  auto set = [&](const char* name, const std::string& value) { props.emplace_back(name, value); };
  set("dds.sec.auth.plugin", "builtin.PKI-DH");
  set("dds.sec.auth.builtin.PKI-DH.identity_ca", "file://" + f.ca);
  set("dds.sec.auth.builtin.PKI-DH.identity_certificate", "file://" + f.cert);
  set("dds.sec.auth.builtin.PKI-DH.private_key", "file://" + f.key);
  set("dds.sec.access.plugin", "builtin.Access-Permissions");
  set("dds.sec.access.builtin.Access-Permissions.permissions_ca", "file://" + f.ca);
  set("dds.sec.access.builtin.Access-Permissions.governance", "file://" + f.governance);
  set("dds.sec.access.builtin.Access-Permissions.permissions", "file://" + f.permissions);
  set("dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC");
  return read_first_line(dir + "/" + sec.role + "/subject.txt");
}

class FastDdsBus final : public BusFor<FastDdsBus> {
 public:
  explicit FastDdsBus(const FastDdsBusOptions& o)
      : core_(std::make_shared<Core>(o.security.enabled(), o.run_id, o.participant_name)) {
    if (o.profiles_file.empty()) throw DdsSetupError("DDS: " + default_dds_profiles_lookup_error());
    o.validate();
    if (!std::ifstream(o.profiles_file).good())
      throw DdsSetupError("DDS: cannot read profiles file " + o.profiles_file);
    if (load_profiles_once(o.profiles_file) != ReturnCode_t::RETCODE_OK)
      throw DdsSetupError("DDS: load_XML_profiles_file(" + o.profiles_file +
                          ") failed (malformed XML or duplicate profile)");
    auto* factory = fdds::DomainParticipantFactory::get_instance();
    fdds::DomainParticipantQos qos;
    if (factory->get_participant_qos_from_profile(o.participant_profile, qos) !=
        ReturnCode_t::RETCODE_OK)
      throw DdsSetupError("DDS: participant profile '" + o.participant_profile +
                          "' not found in " + o.profiles_file);
    // Never fall back to the built-in transports: they multicast discovery onto the LAN.
    if (qos.transport().use_builtin_transports || qos.transport().user_transports.empty())
      throw DdsSetupError("DDS: participant profile '" + o.participant_profile +
                          "' must set useBuiltinTransports=false and list userTransports");
    qos.name(o.participant_name);
    std::string own_subject;
    if (o.security.enabled()) own_subject = set_security_properties(o.security, qos);
    core_->participant = factory->create_participant(static_cast<fdds::DomainId_t>(o.domain_id),
                                                     qos, &core_->identities, fdds::StatusMask::none());
    if (core_->participant == nullptr)
      throw DdsSetupError("DDS: create_participant(domain " + std::to_string(o.domain_id) +
                          ", profile " + o.participant_profile + ") failed" +
                          (o.security.enabled() ? " (DDS-Security: identity '" + o.security.role + "' of " +
                                                      o.security.dir +
                                                      " refused: expired or not signed by its CA, or an "
                                                      "unsigned governance/permissions document?)"
                                                : std::string()));
    core_->identities.set_own(core_->participant->guid().guidPrefix, own_subject);
    core_->identities.set_own_name(o.participant_name);
    core_->publisher = core_->participant->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
    if (core_->publisher == nullptr) throw DdsSetupError("DDS: create_publisher failed");
    core_->subscriber = core_->participant->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
    if (core_->subscriber == nullptr) throw DdsSetupError("DDS: create_subscriber failed");
  }

  template <class Msg>
  std::unique_ptr<Writer<Msg>> make_writer(const Topic<Msg>& t) {
    using Types = IdlOf<Msg>;
    return std::make_unique<DdsWriter<Msg, typename Types::Idl>>(core_, core_->topic<typename Types::PubSub>(t.name),
                                                                 t.qos_profile);
  }
  template <class Msg>
  std::unique_ptr<Reader<Msg>> make_reader(const Topic<Msg>& t) {
    using Types = IdlOf<Msg>;
    return std::make_unique<DdsReader<Msg, typename Types::Idl>>(core_, core_->topic<typename Types::PubSub>(t.name),
                                                                 t.qos_profile);
  }

  bool wait(std::chrono::milliseconds timeout) override { return core_->notifier.wait(timeout); }
  void wake() override { core_->notifier.notify(); }

 private:
  std::shared_ptr<Core> core_;
};

}  // namespace

std::unique_ptr<Bus> make_fastdds_bus(const FastDdsBusOptions& options) {
  return std::make_unique<FastDdsBus>(options);
}

}  // namespace scantwin::net
