// Process skeleton shared by the DDS processes (stage_sim serve, designer serve, monitor,
// twin run), in the style of Fast DDS's hello_world example:
//   parsed options -> Application (constructor creates every entity, throws on failure)
//   -> run() until done or stop() -> exit status.
// SIGINT/SIGTERM call stop(): they are blocked in every thread (masked before the
// middleware starts its threads) and received by one watcher thread with sigwait(), so
// stop() runs in normal thread context, not in a signal handler.
#pragma once

#include <pthread.h>
#include <signal.h>

#include <atomic>
#include <cstdio>
#include <exception>
#include <functional>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>

namespace scantwin::net {

class Application {
 public:
  virtual ~Application() = default;
  // Runs until the job is done or stop() was called; returns the process exit status.
  virtual int run() = 0;
  // Thread-safe; makes run() return soon.
  virtual void stop() = 0;
};

// Receives SIGINT/SIGTERM on a dedicated thread for its lifetime. Construct it before
// any other thread is created (e.g. first thing in main) so every thread inherits the mask.
class StopSignalWatcher {
 public:
  StopSignalWatcher() {
    sigemptyset(&set_);
    sigaddset(&set_, SIGINT);
    sigaddset(&set_, SIGTERM);
    if (pthread_sigmask(SIG_BLOCK, &set_, &old_) != 0)
      throw std::runtime_error("pthread_sigmask failed");
    thread_ = std::thread([this] {
      for (;;) {
        int sig = 0;
        if (sigwait(&set_, &sig) != 0) continue;
        if (closing_.load()) return;
        signal_.store(sig);
        std::function<void()> cb;
        {
          std::lock_guard<std::mutex> lk(m_);
          cb = on_stop_;
        }
        if (cb) cb();
      }
    });
  }
  ~StopSignalWatcher() {
    closing_.store(true);
    pthread_kill(thread_.native_handle(), SIGTERM);
    thread_.join();
    pthread_sigmask(SIG_SETMASK, &old_, nullptr);
  }
  StopSignalWatcher(const StopSignalWatcher&) = delete;
  StopSignalWatcher& operator=(const StopSignalWatcher&) = delete;

  // Called (on the watcher thread) for every SIGINT/SIGTERM; immediately when one
  // already arrived.
  void on_stop(std::function<void()> cb) {
    {
      std::lock_guard<std::mutex> lk(m_);
      on_stop_ = cb;
    }
    if (signal_.load() != 0 && cb) cb();
  }

 private:
  sigset_t set_{};
  sigset_t old_{};
  std::thread thread_;
  std::atomic<bool> closing_{false};
  std::atomic<int> signal_{0};
  std::mutex m_;
  std::function<void()> on_stop_;
};

// The common main(): watcher first, then the application (a setup failure is one line
// on stderr and exit status 1), then run() with SIGINT/SIGTERM wired to stop().
inline int run_application(const std::string& process,
                           const std::function<std::unique_ptr<Application>()>& make) {
  StopSignalWatcher signals;
  std::unique_ptr<Application> app;
  try {
    app = make();
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "%s: %s\n", process.c_str(), e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: setup failed: %s\n", process.c_str(), e.what());
    return 1;
  }
  Application* raw = app.get();
  signals.on_stop([raw] { raw->stop(); });
  int rc = 1;
  try {
    rc = raw->run();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: %s\n", process.c_str(), e.what());
    rc = 1;
  }
  signals.on_stop(nullptr);
  app.reset();
  return rc;
}

}  // namespace scantwin::net
