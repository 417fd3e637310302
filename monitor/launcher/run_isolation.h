// What keeps one `twin run` apart from every other on this machine (issue 18):
//   - its DDS domain id is held for the whole run by an flock'd lock file per domain id
//     (/tmp/scantwin-domains/domain-<D>.lock, or $SCANTWIN_DOMAIN_LOCK_DIR): a run picks the first
//     free id from 100 + pid % 100 on (a given --domain must be free), checked, not hashed;
//   - a random 64-bit run id, written into every sample by the bus (--run-id); a sample of another
//     run is dropped and counted by every reader;
//   - DDS-Security by default: a PKI made afresh in the run folder (another run's participants hold
//     certificates of another CA and are not authenticated), or --security DIR; --insecure opts out.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <ostream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace scantwin::monitor {

// An flock'd domain id; released (and the lock file closed) on destruction or by the kernel when
// the process dies, so a crashed run never blocks its domain.
class DomainLock {
 public:
  DomainLock() = default;
  DomainLock(const DomainLock&) = delete;
  DomainLock& operator=(const DomainLock&) = delete;
  DomainLock(DomainLock&& o) noexcept : fd_(o.fd_), domain_(o.domain_) { o.fd_ = -1; }
  DomainLock& operator=(DomainLock&& o) noexcept {
    std::swap(fd_, o.fd_);
    std::swap(domain_, o.domain_);
    return *this;
  }
  ~DomainLock();
  int domain() const { return domain_; }

  // requested >= 0: that id or std::invalid_argument ("in use by another run"); -1: the first free id
  // in 100..232, then 0..99, from `start` on (std::runtime_error when all are taken).
  static DomainLock acquire(int requested, int start);
  // The lock folder (made if missing).
  static std::filesystem::path lock_dir();

 private:
  int fd_ = -1;
  int domain_ = -1;
};

struct LauncherOptions;

// How a run's children are kept apart from every other participant (the hooks of run_twin()).
struct RunSecurity {
  std::uint64_t run_id = 0;
  std::string dir;      // the PKI folder; empty: --insecure
  bool made = false;    // made afresh for this run (in RUN/security)
  double pki_ms = 0.0;  // wall time openssl took to make it
  std::string describe() const;  // one line for the summary
};
// Throws std::invalid_argument for --security with --insecure, or a --security folder without a PKI.
void validate_run_security(const LauncherOptions& o);
// The run's domain, locked (nullptr when o.domain_is_locked: the caller holds it).
std::unique_ptr<DomainLock> lock_run_domain(const LauncherOptions& o);
// The run id, and the PKI: o.security_dir, nothing (--insecure), or a new one in run/security.
RunSecurity prepare_run_security(const LauncherOptions& o, const std::filesystem::path& run);
// Appends --run-id and --security DIR / --insecure to a child's command.
void add_run_dds_flags(std::vector<std::string>& command, const RunSecurity& s);
// The summary's lines on the samples the processes dropped (samples_rejected events of the report).
void summarize_rejected_samples(const nlohmann::json& report, std::ostream& sum);

// For a caller with its own participant in the run (twin regress's observer): locks a free domain
// from `preferred_domain` on, fixes the run id, makes the run's PKI in run/security (unless
// lo.insecure), and sets lo so that run_twin() uses all three.
struct ObservedRun {
  std::unique_ptr<DomainLock> lock;
  RunSecurity security;
};
ObservedRun prepare_observed_run(LauncherOptions& lo, const std::filesystem::path& run, int preferred_domain);

// A random nonzero run id (std::random_device).
std::uint64_t new_run_id();

// The DDS flags a child of the run gets on top of its own: --run-id and --security DIR (absolute)
// or --insecure.
std::vector<std::string> run_dds_flags(std::uint64_t run_id, const std::string& security_dir);

}  // namespace scantwin::monitor
