// Publishes a process's status and heartbeats on scantwin/status (shared by every node).
#pragma once

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <map>
#include <memory>
#include <string>

#include "idl/bus.h"

namespace scantwin::net {

class StatusPublisher {
 public:
  StatusPublisher(Bus& bus, std::string process, bool echo_to_stderr)
      : writer_(bus.writer(topics::status)), process_(std::move(process)), echo_(echo_to_stderr) {}

  // One status sample; events other than heartbeats are also echoed as "process: text".
  void publish(StatusEvent event, const std::string& text, std::uint32_t scan_id = 0, std::uint32_t design_id = 0,
               ProcessState state = ProcessState::running) {
    StatusMsg s;
    s.process = process_;
    s.pid = static_cast<std::uint32_t>(::getpid());
    s.sequence_number = sequence_++;
    s.state = state;
    s.event = event;
    s.scan_id = scan_id;
    s.design_id = design_id;
    s.text = text;
    writer_->write(s);
    last_ = std::chrono::steady_clock::now();
    if (echo_ && event != StatusEvent::heartbeat) std::fprintf(stderr, "%s: %s\n", process_.c_str(), text.c_str());
  }
  // A samples_rejected event when `reader` dropped samples since the last call (once per change
  // of its count): "<count> samples rejected on <topic>; last: <reason>".
  template <class T>
  void report_rejections(const Reader<T>& reader) {
    const std::size_t n = reader.rejected_samples();
    std::size_t& seen = rejections_seen_[&reader];
    if (n == seen) return;
    seen = n;
    publish(StatusEvent::samples_rejected,
            "warning: " + std::to_string(n) + " received samples rejected; last: " + reader.last_rejection());
  }
  // A heartbeat when nothing was published for a second.
  void heartbeat_if_due(const std::string& text, std::uint32_t design_id = 0) {
    if (std::chrono::steady_clock::now() - last_ >= std::chrono::seconds(1))
      publish(StatusEvent::heartbeat, text, 0, design_id);
  }

 private:
  std::unique_ptr<Writer<StatusMsg>> writer_;
  std::string process_;
  bool echo_;
  std::uint64_t sequence_ = 0;
  std::chrono::steady_clock::time_point last_{};
  std::map<const void*, std::size_t> rejections_seen_;  // per reader: the count last reported
};

}  // namespace scantwin::net
