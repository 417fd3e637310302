// Helpers of the multi-process Fast DDS tests: private domain ids, child processes,
// and the closed-form test payloads both sides compute independently.
#pragma once

#include <dirent.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <spawn.h>
#include <cerrno>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <functional>
#include <string>
#include <thread>
#include <vector>

#include "idl/messages.h"

extern char** environ;

namespace scantwin::net::testing {

// A DDS domain id in 100..199 from the test name and the PID, so tests run in parallel by
// ctest (one process per test) do not discover each other.
inline int private_domain_id(const std::string& salt) {
  std::size_t h = std::hash<std::string>{}(salt) ^ (static_cast<std::size_t>(getpid()) * 2654435761u);
  return 100 + static_cast<int>(h % 100);
}

// Value of axis `a` of sample `i` of chunk `seq` in the error-stream tests (count).
inline double chunk_value(std::uint64_t seq, std::size_t i, int a) {
  return static_cast<double>(seq) * 1.0e4 + static_cast<double>(i) + 0.125 * a;
}

inline ErrorChunkMsg make_test_chunk(std::uint64_t seq, std::size_t samples) {
  ErrorChunkMsg c;
  c.sequence_number = seq;
  c.scan_id = static_cast<std::uint32_t>(seq / 40 + 1);
  c.region = static_cast<std::uint32_t>((seq / 10) % 4 + 1);
  c.regions_in_scan = 4;
  c.first_sample = (seq % 10) * samples;
  c.region_samples = static_cast<std::uint32_t>(10 * samples);
  c.sample_period_s = 1.0e-3;
  c.samples.resize(kNumAxes * samples);
  for (std::size_t i = 0; i < samples; ++i)
    for (int a = 0; a < kNumAxes; ++a) c.samples[kNumAxes * i + a] = chunk_value(seq, i, a);
  return c;
}

// A synthetic FRF of `points` points whose every entry encodes (id, k, o, i).
inline FrequencyResponseMsg make_test_frf(std::uint32_t id, std::size_t points) {
  FrequencyResponseMsg m;
  m.frf_id = id;
  m.measured = true;
  m.source = "test-frf-" + std::to_string(id);
  m.freq_hz.resize(points);
  m.plant_re.resize(36 * points);
  m.plant_im.resize(36 * points);
  m.coherence.resize(36 * points);
  m.controller_re.resize(6 * points);
  m.controller_im.resize(6 * points);
  for (std::size_t k = 0; k < points; ++k) {
    m.freq_hz[k] = 1.0 + 0.5 * static_cast<double>(k);
    for (std::size_t j = 0; j < 36; ++j) {
      m.plant_re[36 * k + j] = id * 1.0e6 + k * 100.0 + j;
      m.plant_im[36 * k + j] = -(id * 1.0e6 + k * 100.0 + j);
      m.coherence[36 * k + j] = 1.0 / (1.0 + j);
    }
    for (std::size_t l = 0; l < 6; ++l) {
      m.controller_re[6 * k + l] = id + 0.25 * l;
      m.controller_im[6 * k + l] = k + 0.5;
    }
  }
  return m;
}

inline FilterSetMsg make_test_filter_set(std::uint32_t design_id) {
  FilterSetMsg f;
  f.design_id = design_id;
  f.designer = "dds_test_peer";
  f.frf_id = design_id;
  f.based_on_scan = 10 + design_id;
  f.axes[0].filters.push_back(PeakFilter{41.1 * design_id, 0.02325, 0.011653});
  f.axes[0].alpha = 1482520.0;
  f.axes[0].predicted_rms_without = 98.57;
  f.axes[0].predicted_rms_with = 25.49;
  f.axes[2].filters.push_back(PeakFilter{100.0, 0.5, 0.1});
  f.axes[2].filters.push_back(PeakFilter{200.0, 0.4, 0.2});
  f.axes[2].compensator = LeadLag::of(600.0, 300.0);  // a lag (issue 20's cascade)
  // alpha after each stage of the axis' cascade (issue 20): alphas that are not short decimals.
  f.axes[2].alpha_stages = {{"single filter (paper)", 1, 0.1 / 3.0},
                            {"peak 2 at 31.83 Hz", 2, 0.2 / 3.0 + 1e-17 * design_id},
                            {"compensator", 3, 1.0 / 7.0}};
  f.axes[2].predicted_rms_without = 41.5;
  f.axes[2].predicted_rms_with = 7.25;
  return f;
}

// ---- child processes ----------------------------------------------------------------------

inline pid_t spawn(const std::vector<std::string>& args) {
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid = -1;
  if (posix_spawn(&pid, argv[0], nullptr, nullptr, argv.data(), environ) != 0) return -1;
  return pid;
}

// Same, with stdout and stderr appended to `log`.
inline pid_t spawn_logged(const std::vector<std::string>& args, const std::string& log) {
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
  posix_spawn_file_actions_adddup2(&fa, 1, 2);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, argv[0], &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  return rc == 0 ? pid : -1;
}

// Exit status of the child, -1 on timeout (child still running), 128 + signal if killed, -3 if it
// is not (or no longer) a child of this process (already reaped).
inline int wait_exit(pid_t pid, std::chrono::milliseconds timeout) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  for (;;) {
    int st = 0;
    const pid_t r = waitpid(pid, &st, WNOHANG);
    if (r == pid) {
      if (WIFEXITED(st)) return WEXITSTATUS(st);
      if (WIFSIGNALED(st)) return 128 + WTERMSIG(st);
      return -2;
    }
    if (r < 0 && errno == ECHILD) return -3;
    if (std::chrono::steady_clock::now() > end) return -1;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

// Ends a child that is still running (SIGKILL) and reaps it; for test cleanup. A child already
// reaped (by wait_exit) is left alone: before 2026-12-13 that case waited 5 s and sent SIGKILL to a
// pid that was no longer ours.
inline void reap(pid_t pid) {
  if (pid <= 0) return;
  if (wait_exit(pid, std::chrono::milliseconds(0)) == -1) {
    kill(pid, SIGKILL);
    wait_exit(pid, std::chrono::milliseconds(5000));
  }
}

// What `fastdds shm clean` does for data segments (the tool is not packaged in Debian):
// removes /dev/shm/fastrtps_<id> segments whose "_el" lock file is no longer locked by a
// live process (left behind by SIGKILL). Returns the number of segments removed.
inline int remove_stale_fastdds_segments() {
  int removed = 0;
  DIR* d = opendir("/dev/shm");
  if (d == nullptr) return 0;
  std::vector<std::string> stale;
  while (dirent* e = readdir(d)) {
    const std::string n = e->d_name;
    if (n.rfind("fastrtps_", 0) != 0 || n.rfind("fastrtps_port", 0) == 0) continue;
    if (n.size() < 3 || n.compare(n.size() - 3, 3, "_el") != 0) continue;
    const std::string el = "/dev/shm/" + n;
    const int fd = open(el.c_str(), O_RDWR);
    if (fd < 0) continue;
    if (flock(fd, LOCK_EX | LOCK_NB) == 0) stale.push_back(el.substr(0, el.size() - 3));
    close(fd);
  }
  closedir(d);
  for (const auto& seg : stale) {
    if (unlink(seg.c_str()) == 0) ++removed;
    unlink((seg + "_el").c_str());
  }
  return removed;
}

// Polls `pred` until true or timeout.
inline bool eventually(const std::function<bool()>& pred, std::chrono::milliseconds timeout,
                       std::chrono::milliseconds step = std::chrono::milliseconds(10)) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < end) {
    if (pred()) return true;
    std::this_thread::sleep_for(step);
  }
  return pred();
}

}  // namespace scantwin::net::testing
