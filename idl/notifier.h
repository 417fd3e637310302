// Wakes a node's loop when any of its readers received data (used by both bus implementations).
#pragma once

#include <chrono>
#include <condition_variable>
#include <mutex>

namespace scantwin::net {

class Notifier {
 public:
  void notify() {
    {
      std::lock_guard<std::mutex> lk(m_);
      pending_ = true;
    }
    cv_.notify_all();
  }
  // True when notified since the last wait (or during it), false on timeout.
  bool wait(std::chrono::milliseconds timeout) {
    std::unique_lock<std::mutex> lk(m_);
    const bool woke = cv_.wait_for(lk, timeout, [&] { return pending_; });
    pending_ = false;
    return woke;
  }

 private:
  std::mutex m_;
  std::condition_variable cv_;
  bool pending_ = false;
};

}  // namespace scantwin::net
