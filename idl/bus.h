// The message-bus interface node logic talks to (Drake-style adapter, cf. DrakeLcmInterface).
//
// Pure C++: no Fast DDS header. Two implementations:
//   - FastDdsBus (idl/fastdds_bus.h): the real thing, one DomainParticipant per Bus;
//   - MemoryBus  (idl/memory_bus.h): in-process, for unit tests of node logic.
// Writers publish; readers queue what arrives (never dropping: the adapter drains the
// middleware's history into an unbounded queue) and the node takes it from its own thread.
// Bus::wait() sleeps until any reader of this bus has data, wake() was called, or timeout.
#pragma once

#include <chrono>
#include <cstddef>
#include <memory>

#include "idl/messages.h"

namespace scantwin::net {

template <class T>
class Writer {
 public:
  virtual ~Writer() = default;
  // Publishes one sample; throws std::runtime_error when the middleware refuses it.
  virtual void write(const T& sample) = 0;
  // Number of readers currently matched (discovered and QoS-compatible).
  virtual int matched_readers() const = 0;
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
};

// Which QoS a writer/reader gets (profile names in idl/scantwin_dds_profiles.xml).
class Bus {
 public:
  virtual ~Bus() = default;

  virtual std::unique_ptr<Writer<ErrorChunkMsg>> create_error_writer() = 0;
  virtual std::unique_ptr<Writer<FrequencyResponseMsg>> create_frf_writer() = 0;
  virtual std::unique_ptr<Writer<FilterSetMsg>> create_filter_writer() = 0;
  virtual std::unique_ptr<Writer<RmsReportMsg>> create_rms_writer() = 0;
  virtual std::unique_ptr<Writer<StatusMsg>> create_status_writer() = 0;
  virtual std::unique_ptr<Writer<DesignRequestMsg>> create_design_request_writer() = 0;

  virtual std::unique_ptr<Reader<ErrorChunkMsg>> create_error_reader() = 0;
  virtual std::unique_ptr<Reader<FrequencyResponseMsg>> create_frf_reader() = 0;
  virtual std::unique_ptr<Reader<FilterSetMsg>> create_filter_reader() = 0;
  virtual std::unique_ptr<Reader<RmsReportMsg>> create_rms_reader() = 0;
  virtual std::unique_ptr<Reader<StatusMsg>> create_status_reader() = 0;
  virtual std::unique_ptr<Reader<DesignRequestMsg>> create_design_request_reader() = 0;

  // Sleeps until a reader of this bus received data since the last wait(), wake() was
  // called, or `timeout` passed. Returns true when woken by data or wake().
  virtual bool wait(std::chrono::milliseconds timeout) = 0;
  virtual void wake() = 0;
};

}  // namespace scantwin::net
