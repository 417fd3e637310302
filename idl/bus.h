// The message-bus interface node logic talks to (Drake-style adapter, cf. DrakeLcmInterface).
//
// Pure C++: no Fast DDS header. Two implementations:
//   - FastDdsBus (idl/fastdds/fastdds_bus.h): the real thing, one DomainParticipant per Bus;
//   - MemoryBus  (idl/memory_bus.h): in-process, for unit tests of node logic.
// bus.writer(topics::errors) / bus.reader(topics::frf) (idl/topics.h) are generic over topics:
// the descriptor names the topic and its QoS, its type the message. Writers publish; readers
// queue what arrives (never dropping: the adapter drains the middleware's history into an
// unbounded queue) and the node takes it from its own thread.
// Bus::wait() sleeps until any reader of this bus has data, wake() was called, or timeout.
#pragma once

#include <chrono>
#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include "idl/messages.h"
#include "idl/topics.h"

namespace scantwin::net {

template <class T>
class Writer {
 public:
  virtual ~Writer() = default;
  // Publishes one sample; throws std::runtime_error when the middleware refuses it.
  virtual void write(const T& sample) = 0;
  // Number of readers currently matched (discovered and QoS-compatible).
  virtual int matched_readers() const = 0;
  // The participant names of the matched readers, one per reader, sorted (the name a process
  // announces in discovery: "designer", "monitor"...; "" where it is not known yet). Readiness by
  // role: a third-party observer does not stand in for the monitor.
  virtual std::vector<std::string> matched_reader_participants() const = 0;
  // Blocks until every matched reader acknowledged every sample written so far, or the
  // timeout expired (returns false). A best-effort flow control for deep KEEP_LAST streams.
  virtual bool wait_for_acknowledgments(std::chrono::milliseconds timeout) = 0;
};

template <class T>
class Reader {
 public:
  virtual ~Reader() = default;
  // Moves the oldest queued sample into `out`; false (and `out` untouched) when none.
  virtual bool take(T& out) = 0;
  // Number of writers currently matched, and how many of them are alive (liveliness lease).
  virtual int matched_writers() const = 0;
  virtual int alive_writers() const = 0;
  // Samples the middleware reported lost (sample_lost status), since creation.
  virtual std::size_t lost_samples() const = 0;
  // Samples received but dropped, since creation: undecodable (wrong encapsulation, truncated,
  // a length past the payload, any decode exception) or out of range for their type
  // (validate() in idl/messages.h). The reader goes on with the next sample.
  virtual std::size_t rejected_samples() const = 0;
  // Why the last rejected sample was dropped (one line); empty while none was.
  virtual std::string last_rejection() const = 0;
};

// The endpoints of one message type: a virtual pair per type, generated for every type by
// BusFor below, so each implementation writes its endpoints once, as templates over the type.
template <class T>
class EndpointFactory {
 public:
  virtual ~EndpointFactory() = default;
  virtual std::unique_ptr<Writer<T>> create_writer(const Topic<T>& topic) = 0;
  virtual std::unique_ptr<Reader<T>> create_reader(const Topic<T>& topic) = 0;
};

// Every message type a bus carries (the types of idl/topics.h), as F<types...>.
template <template <class...> class F>
using WithMessageTypes =
    F<ErrorChunkMsg, FrequencyResponseMsg, FilterSetMsg, RmsReportMsg, StatusMsg, DesignRequestMsg>;

template <class... Ts>
class EndpointFactories : public EndpointFactory<Ts>... {};

class Bus : public WithMessageTypes<EndpointFactories> {
 public:
  // Throws std::runtime_error (DdsSetupError on Fast DDS) when the middleware refuses the entity.
  template <class T>
  std::unique_ptr<Writer<T>> writer(const Topic<T>& topic) {
    return static_cast<EndpointFactory<T>&>(*this).create_writer(topic);
  }
  template <class T>
  std::unique_ptr<Reader<T>> reader(const Topic<T>& topic) {
    return static_cast<EndpointFactory<T>&>(*this).create_reader(topic);
  }

  // Sleeps until a reader of this bus received data since the last wait(), wake() was
  // called, or `timeout` passed. Returns true when woken by data or wake().
  virtual bool wait(std::chrono::milliseconds timeout) = 0;
  virtual void wake() = 0;
};

// Overrides every message type's factory with Impl's member templates make_writer<T>(topic) /
// make_reader<T>(topic): an implementation is `class X final : public BusFor<X>` (befriending
// BusImpl<X, ...> when those are private).
template <class Impl, class... Ts>
class BusImpl;
template <class Impl>
class BusImpl<Impl> : public Bus {};
template <class Impl, class T, class... Ts>
class BusImpl<Impl, T, Ts...> : public BusImpl<Impl, Ts...> {
 public:
  std::unique_ptr<Writer<T>> create_writer(const Topic<T>& topic) override {
    return static_cast<Impl&>(*this).template make_writer<T>(topic);
  }
  std::unique_ptr<Reader<T>> create_reader(const Topic<T>& topic) override {
    return static_cast<Impl&>(*this).template make_reader<T>(topic);
  }
};

template <class Impl>
struct BusImplOf {
  template <class... Ts>
  using type = BusImpl<Impl, Ts...>;
};
template <class Impl>
using BusFor = WithMessageTypes<BusImplOf<Impl>::template type>;

}  // namespace scantwin::net
