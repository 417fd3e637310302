// In-process implementation of idl/bus.h, for unit tests of node logic (no middleware).
//
// Several MemoryBus objects on one MemoryDomain behave like processes on one DDS domain:
// every writer delivers to every reader of its topic on the domain. The QoS of the shipped
// profile is imitated where node logic depends on it: frf and filters are TRANSIENT_LOCAL
// KEEP_LAST 1 (a late reader gets the last sample), status keeps the last 64 for late
// readers, errors and rms are VOLATILE. Delivery is synchronous and lossless.
#pragma once

#include <deque>
#include <memory>
#include <mutex>
#include <tuple>
#include <vector>

#include "idl/bus.h"
#include "idl/notifier.h"

namespace scantwin::net {

class MemoryDomain {
 public:
  template <class T>
  struct Queue {
    std::mutex m;
    std::deque<T> items;
    std::shared_ptr<net::Notifier> notifier;
  };

  template <class T>
  struct Topic {
    std::vector<std::weak_ptr<Queue<T>>> readers;
    std::deque<T> retained;  // for late joiners
    std::size_t retain_depth = 0;
    int writers = 0;
  };

  MemoryDomain() {
    std::get<Topic<FrequencyResponseMsg>>(topics_).retain_depth = 1;
    std::get<Topic<FilterSetMsg>>(topics_).retain_depth = 1;
    std::get<Topic<StatusMsg>>(topics_).retain_depth = 64;
  }

  template <class T>
  void publish(const T& sample) {
    std::lock_guard<std::mutex> lk(m_);
    auto& t = std::get<Topic<T>>(topics_);
    if (t.retain_depth > 0) {
      t.retained.push_back(sample);
      while (t.retained.size() > t.retain_depth) t.retained.pop_front();
    }
    for (auto& w : t.readers) {
      if (auto q = w.lock()) {
        {
          std::lock_guard<std::mutex> qlk(q->m);
          q->items.push_back(sample);
        }
        q->notifier->notify();
      }
    }
  }

  template <class T>
  std::shared_ptr<Queue<T>> add_reader(std::shared_ptr<net::Notifier> notifier) {
    std::lock_guard<std::mutex> lk(m_);
    auto q = std::make_shared<Queue<T>>();
    q->notifier = std::move(notifier);
    auto& t = std::get<Topic<T>>(topics_);
    q->items.assign(t.retained.begin(), t.retained.end());
    t.readers.push_back(q);
    if (!q->items.empty()) q->notifier->notify();
    return q;
  }

  template <class T>
  void add_writer(int delta) {
    std::lock_guard<std::mutex> lk(m_);
    std::get<Topic<T>>(topics_).writers += delta;
  }

  template <class T>
  int writers() {
    std::lock_guard<std::mutex> lk(m_);
    return std::get<Topic<T>>(topics_).writers;
  }

  template <class T>
  int readers() {
    std::lock_guard<std::mutex> lk(m_);
    int n = 0;
    for (auto& w : std::get<Topic<T>>(topics_).readers) n += w.expired() ? 0 : 1;
    return n;
  }

 private:
  std::mutex m_;
  std::tuple<Topic<ErrorChunkMsg>, Topic<FrequencyResponseMsg>, Topic<FilterSetMsg>,
             Topic<RmsReportMsg>, Topic<StatusMsg>, Topic<DesignRequestMsg>>
      topics_;
};

class MemoryBus final : public Bus {
 public:
  explicit MemoryBus(std::shared_ptr<MemoryDomain> domain)
      : domain_(std::move(domain)), notifier_(std::make_shared<Notifier>()) {}

  std::unique_ptr<Writer<ErrorChunkMsg>> create_error_writer() override { return writer<ErrorChunkMsg>(); }
  std::unique_ptr<Writer<FrequencyResponseMsg>> create_frf_writer() override { return writer<FrequencyResponseMsg>(); }
  std::unique_ptr<Writer<FilterSetMsg>> create_filter_writer() override { return writer<FilterSetMsg>(); }
  std::unique_ptr<Writer<RmsReportMsg>> create_rms_writer() override { return writer<RmsReportMsg>(); }
  std::unique_ptr<Writer<StatusMsg>> create_status_writer() override { return writer<StatusMsg>(); }
  std::unique_ptr<Writer<DesignRequestMsg>> create_design_request_writer() override { return writer<DesignRequestMsg>(); }

  std::unique_ptr<Reader<ErrorChunkMsg>> create_error_reader() override { return reader<ErrorChunkMsg>(); }
  std::unique_ptr<Reader<FrequencyResponseMsg>> create_frf_reader() override { return reader<FrequencyResponseMsg>(); }
  std::unique_ptr<Reader<FilterSetMsg>> create_filter_reader() override { return reader<FilterSetMsg>(); }
  std::unique_ptr<Reader<RmsReportMsg>> create_rms_reader() override { return reader<RmsReportMsg>(); }
  std::unique_ptr<Reader<StatusMsg>> create_status_reader() override { return reader<StatusMsg>(); }
  std::unique_ptr<Reader<DesignRequestMsg>> create_design_request_reader() override { return reader<DesignRequestMsg>(); }

  bool wait(std::chrono::milliseconds timeout) override { return notifier_->wait(timeout); }
  void wake() override { notifier_->notify(); }

 private:
  template <class T>
  class MemWriter final : public Writer<T> {
   public:
    explicit MemWriter(std::shared_ptr<MemoryDomain> d) : d_(std::move(d)) { d_->add_writer<T>(+1); }
    ~MemWriter() override { d_->add_writer<T>(-1); }
    void write(const T& s) override { d_->publish(s); }
    int matched_readers() const override { return d_->readers<T>(); }
    bool wait_for_acknowledgments(std::chrono::milliseconds) override { return true; }

   private:
    std::shared_ptr<MemoryDomain> d_;
  };

  template <class T>
  class MemReader final : public Reader<T> {
   public:
    MemReader(std::shared_ptr<MemoryDomain> d, std::shared_ptr<MemoryDomain::Queue<T>> q)
        : d_(std::move(d)), q_(std::move(q)) {}
    bool take(T& out) override {
      std::lock_guard<std::mutex> lk(q_->m);
      if (q_->items.empty()) return false;
      out = std::move(q_->items.front());
      q_->items.pop_front();
      return true;
    }
    int matched_writers() const override { return d_->writers<T>(); }
    int alive_writers() const override { return d_->writers<T>(); }
    std::size_t lost_samples() const override { return 0; }

   private:
    std::shared_ptr<MemoryDomain> d_;
    std::shared_ptr<MemoryDomain::Queue<T>> q_;
  };

  template <class T>
  std::unique_ptr<Writer<T>> writer() {
    return std::make_unique<MemWriter<T>>(domain_);
  }
  template <class T>
  std::unique_ptr<Reader<T>> reader() {
    return std::make_unique<MemReader<T>>(domain_, domain_->add_reader<T>(notifier_));
  }

  std::shared_ptr<MemoryDomain> domain_;
  std::shared_ptr<Notifier> notifier_;
};

}  // namespace scantwin::net
