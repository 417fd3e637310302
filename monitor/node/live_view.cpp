#include "monitor/node/live_view.h"

namespace scantwin::monitor {

void LiveView::publish(std::string json, bool final) {
  {
    std::lock_guard<std::mutex> lk(m_);
    s_.json = std::move(json);
    s_.final = final;
    ++s_.version;
  }
  cv_.notify_all();
}

LiveView::Snapshot LiveView::snapshot() const {
  std::lock_guard<std::mutex> lk(m_);
  return s_;
}

LiveView::Snapshot LiveView::wait_newer(std::uint64_t seen, std::chrono::milliseconds timeout) const {
  std::unique_lock<std::mutex> lk(m_);
  cv_.wait_for(lk, timeout, [&] { return closed_ || s_.version > seen; });
  return s_;
}

void LiveView::close() {
  {
    std::lock_guard<std::mutex> lk(m_);
    closed_ = true;
  }
  cv_.notify_all();
}

bool LiveView::closed() const {
  std::lock_guard<std::mutex> lk(m_);
  return closed_;
}

}  // namespace scantwin::monitor
