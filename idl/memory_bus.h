// In-process implementation of idl/bus.h, for unit tests of node logic (no middleware).
//
// Several MemoryBus objects on one MemoryDomain behave like processes on one DDS domain:
// every writer delivers to every reader of its topic on the domain. The QoS of the shipped
// profile is imitated where node logic depends on it: a reader created later gets the last
// Topic::memory_retained samples (idl/topics.h: frf and filters 1, status 64, as
// TRANSIENT_LOCAL), the other topics are VOLATILE. Delivery is synchronous and lossless.
#pragma once

#include <algorithm>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <typeindex>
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
    std::string participant;  // the reading bus's name
  };

  template <class T>
  void publish(const Topic<T>& topic, const T& sample) {
    std::lock_guard<std::mutex> lk(m_);
    auto& t = state(topic);
    if (topic.memory_retained > 0) {
      t.retained.push_back(sample);
      while (t.retained.size() > topic.memory_retained) t.retained.pop_front();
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
  std::shared_ptr<Queue<T>> add_reader(const Topic<T>& topic, std::shared_ptr<net::Notifier> notifier,
                                       std::string participant = {}) {
    std::lock_guard<std::mutex> lk(m_);
    auto q = std::make_shared<Queue<T>>();
    q->notifier = std::move(notifier);
    q->participant = std::move(participant);
    auto& t = state(topic);
    q->items.assign(t.retained.begin(), t.retained.end());
    t.readers.push_back(q);
    if (!q->items.empty()) q->notifier->notify();
    return q;
  }

  template <class T>
  void add_writer(const Topic<T>& topic, int delta) {
    std::lock_guard<std::mutex> lk(m_);
    state(topic).writers += delta;
  }

  template <class T>
  int writers(const Topic<T>& topic) {
    std::lock_guard<std::mutex> lk(m_);
    return state(topic).writers;
  }

  template <class T>
  int readers(const Topic<T>& topic) {
    std::lock_guard<std::mutex> lk(m_);
    int n = 0;
    for (auto& w : state(topic).readers) n += w.expired() ? 0 : 1;
    return n;
  }

  template <class T>
  std::vector<std::string> reader_participants(const Topic<T>& topic) {
    std::lock_guard<std::mutex> lk(m_);
    std::vector<std::string> names;
    for (auto& w : state(topic).readers)
      if (auto q = w.lock()) names.push_back(q->participant);
    std::sort(names.begin(), names.end());
    return names;
  }

 private:
  template <class T>
  struct TopicState {
    std::vector<std::weak_ptr<Queue<T>>> readers;
    std::deque<T> retained;  // for late joiners
    int writers = 0;
  };
  struct AnyTopic {
    std::type_index type;
    std::shared_ptr<void> state;  // TopicState<T> of that type
  };

  // The topic's state, created on first use (call with m_ held). As on DDS, one name carries
  // one type.
  template <class T>
  TopicState<T>& state(const Topic<T>& topic) {
    auto it = topics_.find(topic.name);
    if (it == topics_.end())
      it = topics_.emplace(topic.name, AnyTopic{typeid(T), std::make_shared<TopicState<T>>()}).first;
    else if (it->second.type != typeid(T))
      throw std::invalid_argument(std::string("MemoryBus: topic ") + topic.name + " already carries another type");
    return *static_cast<TopicState<T>*>(it->second.state.get());
  }

  std::mutex m_;
  std::map<std::string, AnyTopic> topics_;
};

class MemoryBus final : public BusFor<MemoryBus> {
 public:
  // participant: the name its readers are matched under (FastDdsBusOptions::participant_name).
  explicit MemoryBus(std::shared_ptr<MemoryDomain> domain, std::string participant = {})
      : domain_(std::move(domain)), notifier_(std::make_shared<Notifier>()), participant_(std::move(participant)) {}

  template <class T>
  std::unique_ptr<Writer<T>> make_writer(const Topic<T>& topic) {
    return std::make_unique<MemWriter<T>>(domain_, topic);
  }
  template <class T>
  std::unique_ptr<Reader<T>> make_reader(const Topic<T>& topic) {
    return std::make_unique<MemReader<T>>(domain_, topic, domain_->add_reader(topic, notifier_, participant_));
  }

  bool wait(std::chrono::milliseconds timeout) override { return notifier_->wait(timeout); }
  void wake() override { notifier_->notify(); }

 private:
  template <class T>
  class MemWriter final : public Writer<T> {
   public:
    MemWriter(std::shared_ptr<MemoryDomain> d, const Topic<T>& topic) : d_(std::move(d)), topic_(topic) {
      d_->add_writer(topic_, +1);
    }
    ~MemWriter() override { d_->add_writer(topic_, -1); }
    void write(const T& s) override { d_->publish(topic_, s); }
    int matched_readers() const override { return d_->readers(topic_); }
    std::vector<std::string> matched_reader_participants() const override { return d_->reader_participants(topic_); }
    bool wait_for_acknowledgments(std::chrono::milliseconds) override { return true; }

   private:
    std::shared_ptr<MemoryDomain> d_;
    Topic<T> topic_;
  };

  template <class T>
  class MemReader final : public Reader<T> {
   public:
    MemReader(std::shared_ptr<MemoryDomain> d, const Topic<T>& topic, std::shared_ptr<MemoryDomain::Queue<T>> q)
        : d_(std::move(d)), topic_(topic), q_(std::move(q)) {}
    bool take(T& out) override {
      std::lock_guard<std::mutex> lk(q_->m);
      if (q_->items.empty()) return false;
      out = std::move(q_->items.front());
      q_->items.pop_front();
      return true;
    }
    int matched_writers() const override { return d_->writers(topic_); }
    int alive_writers() const override { return d_->writers(topic_); }
    std::size_t lost_samples() const override { return 0; }
    // In-process samples are the writer's own structs: nothing to decode, none rejected.
    std::size_t rejected_samples() const override { return 0; }
    std::string last_rejection() const override { return {}; }

   private:
    std::shared_ptr<MemoryDomain> d_;
    Topic<T> topic_;
    std::shared_ptr<MemoryDomain::Queue<T>> q_;
  };

  std::shared_ptr<MemoryDomain> domain_;
  std::shared_ptr<Notifier> notifier_;
  std::string participant_;
};

}  // namespace scantwin::net
