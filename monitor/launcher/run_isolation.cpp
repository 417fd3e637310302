#include "monitor/launcher/run_isolation.h"
#include "monitor/launcher/launcher.h"
#include "monitor/launcher/security_pki.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <map>
#include <cstdlib>
#include <cstring>
#include <random>
#include <stdexcept>

#include "idl/security_policy.h"
#include "twin/format.h"

namespace scantwin::monitor {

namespace fs = std::filesystem;

DomainLock::~DomainLock() {
  if (fd_ >= 0) ::close(fd_);  // closing the descriptor releases the flock
}

fs::path DomainLock::lock_dir() {
  const char* env = std::getenv("SCANTWIN_DOMAIN_LOCK_DIR");
  fs::path d = env != nullptr && env[0] != '\0' ? fs::path(env) : fs::path("/tmp/scantwin-domains");
  std::error_code ec;
  fs::create_directories(d, ec);
  ::chmod(d.c_str(), 01777);  // shared by every user's runs, like /tmp (fails harmlessly if not ours)
  return d;
}

namespace {

// -1: taken by another live run; otherwise the locked descriptor.
int try_lock(const fs::path& dir, int domain) {
  const fs::path p = dir / ("domain-" + std::to_string(domain) + ".lock");
  const int fd = ::open(p.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
  if (fd < 0) throw std::runtime_error("cannot open the domain lock file " + p.string() + ": " + std::strerror(errno));
  if (::flock(fd, LOCK_EX | LOCK_NB) == 0) return fd;
  const int err = errno;
  ::close(fd);
  if (err == EWOULDBLOCK) return -1;
  throw std::runtime_error("cannot lock " + p.string() + ": " + std::strerror(err));
}

}  // namespace

DomainLock DomainLock::acquire(int requested, int start) {
  const fs::path dir = lock_dir();
  DomainLock l;
  if (requested >= 0) {
    l.fd_ = try_lock(dir, requested);
    if (l.fd_ < 0)
      throw std::invalid_argument("--domain " + std::to_string(requested) + " is in use by another run on this machine (" +
                                  (dir / ("domain-" + std::to_string(requested) + ".lock")).string() +
                                  " is locked); choose another or leave --domain out");
    l.domain_ = requested;
    return l;
  }
  // 100..232 first (0..99 are what people use by hand), from `start`, wrapping.
  constexpr int kLo = 100, kHi = 232;
  const int n = kHi - kLo + 1;
  for (int i = 0; i < n + kLo; ++i) {
    const int d = i < n ? kLo + ((start - kLo) % n + n + i) % n : i - n;
    l.fd_ = try_lock(dir, d);
    if (l.fd_ >= 0) {
      l.domain_ = d;
      return l;
    }
  }
  throw std::runtime_error("every DDS domain id 0..232 is in use by a run on this machine");
}

std::uint64_t new_run_id() {
  std::random_device rd;
  std::uint64_t id = 0;
  while (id == 0) id = (static_cast<std::uint64_t>(rd()) << 32) ^ rd();
  return id;
}

std::vector<std::string> run_dds_flags(std::uint64_t run_id, const std::string& security_dir) {
  std::vector<std::string> f = {"--run-id", std::to_string(run_id)};
  if (security_dir.empty()) {
    f.push_back("--insecure");
  } else {
    f.push_back("--security");
    f.push_back(fs::absolute(security_dir).string());
  }
  return f;
}

std::string RunSecurity::describe() const {
  std::string s = "run id " + std::to_string(run_id) + ", DDS-Security ";
  if (dir.empty()) return s + "OFF (--insecure: any participant on the domain is heard)";
  s += "on (PKI-DH, Access-Permissions, AES-GCM-GMAC; PKI " + dir;
  if (made) s += ", made for this run in " + format_c("%.0f", pki_ms) + " ms";
  return s + ")";
}

void validate_run_security(const LauncherOptions& o) {
  if (o.insecure && !o.security_dir.empty()) throw std::invalid_argument("--security and --insecure exclude each other");
  if (o.security_dir.empty()) return;
  for (const char* role : {"stage_sim", "designer", "monitor"}) {
    const net::SecurityFiles f = net::security_files(o.security_dir, role);
    for (const std::string* p : {&f.ca, &f.governance, &f.permissions, &f.cert, &f.key})
      if (!fs::is_regular_file(*p))
        throw std::invalid_argument("--security " + o.security_dir + ": " + *p +
                                    " missing (make the folder with `twin security init DIR`)");
  }
}

std::unique_ptr<DomainLock> lock_run_domain(const LauncherOptions& o) {
  if (o.domain_is_locked) return nullptr;
  return std::make_unique<DomainLock>(DomainLock::acquire(o.domain, 100 + static_cast<int>(getpid() % 100)));
}

RunSecurity prepare_run_security(const LauncherOptions& o, const fs::path& run) {
  RunSecurity s;
  s.run_id = o.run_id != 0 ? o.run_id : new_run_id();
  if (o.insecure) return s;
  if (!o.security_dir.empty()) {
    s.dir = fs::absolute(o.security_dir).string();
    return s;
  }
  const auto t0 = std::chrono::steady_clock::now();
  PkiOptions po;
  po.label = "scantwin run " + std::to_string(s.run_id);
  make_run_pki(run / "security", po);
  s.pki_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  s.dir = fs::absolute(run / "security").string();
  s.made = true;
  return s;
}

ObservedRun prepare_observed_run(LauncherOptions& lo, const fs::path& run, int preferred_domain) {
  ObservedRun r;
  r.lock = std::make_unique<DomainLock>(DomainLock::acquire(-1, preferred_domain));
  lo.domain = r.lock->domain();
  lo.domain_is_locked = true;
  r.security = prepare_run_security(lo, run);
  lo.run_id = r.security.run_id;
  if (!r.security.dir.empty()) lo.security_dir = r.security.dir;
  return r;
}

void add_run_dds_flags(std::vector<std::string>& command, const RunSecurity& s) {
  for (auto& f : run_dds_flags(s.run_id, s.dir)) command.push_back(std::move(f));
}

void summarize_rejected_samples(const nlohmann::json& report, std::ostream& sum) {
  // The last samples_rejected event of each process carries its last reason; the counts per process
  // and topic are the report's rejected_samples_by_process (the monitor's own readers included).
  std::map<std::string, std::string> last;
  const nlohmann::json events = report.value("events", nlohmann::json::array());
  for (const auto& e : events)
    if (e.value("event", "") == "samples_rejected") last[e.value("process", "?")] = e.value("text", "");
  const nlohmann::json by = report.value("rejected_samples_by_process", nlohmann::json::object());
  if (last.empty() && by.empty()) {
    sum << "Received samples rejected (undecodable, out of range, or of another run): none\n";
    return;
  }
  sum << "Received samples rejected (undecodable, out of range, or of another run):\n";
  for (const auto& [process, topics] : by.items()) {
    std::string counts;
    for (const auto& [topic, n] : topics.items())
      counts += (counts.empty() ? "" : ", ") + std::to_string(n.get<std::uint64_t>()) + " on " + topic;
    sum << "  " << process << (process == "monitor" ? " (own readers)" : "") << ": " << counts << "\n";
  }
  for (const auto& [process, text] : last) {
    const std::size_t at = text.find("; last: ");
    sum << "    " << process << ", last: " << (at == std::string::npos ? text : text.substr(at + 8)) << "\n";
  }
}

}  // namespace scantwin::monitor
