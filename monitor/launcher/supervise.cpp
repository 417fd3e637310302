#include "monitor/launcher/supervise.h"

#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace scantwin::monitor {

void RestartPolicy::validate() const {
  if (max_restarts < 0 || max_restarts > 100) throw std::invalid_argument("--max-restarts must be in 0..100");
  if (!(backoff_s >= 0.0 && backoff_s <= 600.0)) throw std::invalid_argument("--restart-backoff must be in 0..600 s");
}

pid_t spawn_supervised(const std::vector<std::string>& args, const std::filesystem::path& log) {
  if (args.empty()) throw std::invalid_argument("spawn_supervised: no program");
  // Everything the child needs is prepared before fork(): after it, only async-signal-safe calls.
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  const int out = ::open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (out < 0) throw std::runtime_error("cannot start " + args[0] + ": " + log.string() + ": " + std::strerror(errno));
  int pipefd[2];
  if (::pipe2(pipefd, O_CLOEXEC) != 0) {
    ::close(out);
    throw std::runtime_error("cannot start " + args[0] + ": pipe: " + std::strerror(errno));
  }
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid == 0) {
    // Dies with the launcher. SIGTERM, not SIGKILL: the children stop as on a normal stop (the
    // monitor writes its report). The check after prctl closes the race with a parent that
    // died before it.
    ::prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (::getppid() != parent) ::_exit(127);
    // The launcher and its children (dump_stacks' gdb) may attach to it under Yama's ptrace_scope 1.
    ::prctl(PR_SET_PTRACER, static_cast<unsigned long>(parent), 0, 0, 0);
    ::dup2(out, 1);
    ::dup2(out, 2);
    struct sigaction dfl;
    std::memset(&dfl, 0, sizeof dfl);
    dfl.sa_handler = SIG_DFL;
    ::sigaction(SIGINT, &dfl, nullptr);
    ::sigaction(SIGTERM, &dfl, nullptr);
    sigset_t none;
    sigemptyset(&none);
    ::sigprocmask(SIG_SETMASK, &none, nullptr);
    ::execv(argv[0], argv.data());
    const int e = errno;
    (void)!::write(pipefd[1], &e, sizeof e);
    ::_exit(127);
  }
  const int fork_errno = errno;
  ::close(out);
  ::close(pipefd[1]);
  if (pid < 0) {
    ::close(pipefd[0]);
    throw std::runtime_error("cannot start " + args[0] + ": fork: " + std::strerror(fork_errno));
  }
  int child_errno = 0;
  ssize_t n;
  do n = ::read(pipefd[0], &child_errno, sizeof child_errno);
  while (n < 0 && errno == EINTR);
  ::close(pipefd[0]);
  if (n == static_cast<ssize_t>(sizeof child_errno)) {
    ::waitpid(pid, nullptr, 0);
    throw std::runtime_error("cannot start " + args[0] + ": " + std::strerror(child_errno));
  }
  return pid;
}

std::string SupervisedChild::describe() const {
  if (WIFEXITED(status)) return "exited with status " + std::to_string(WEXITSTATUS(status));
  if (WIFSIGNALED(status)) return std::string("killed by signal ") + strsignal(WTERMSIG(status));
  return "ended";
}

void SupervisedChild::start() {
  const auto& a = (restarts > 0 && !restart_args.empty()) ? restart_args : args;
  pid = spawn_supervised(a, log);
  running = true;
  restart_pending = false;
}

bool SupervisedChild::poll() {
  if (!running) return false;
  int st = 0;
  if (::waitpid(pid, &st, WNOHANG) == pid) {
    running = false;
    status = st;
    return true;
  }
  return false;
}

namespace {

// pid -> parent pid of every process in /proc.
std::map<pid_t, pid_t> parent_pids() {
  std::map<pid_t, pid_t> out;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator("/proc", ec)) {
    const std::string n = e.path().filename().string();
    if (n.empty() || n.find_first_not_of("0123456789") != std::string::npos) continue;
    std::ifstream f(e.path() / "stat");
    std::string line;
    if (!std::getline(f, line)) continue;
    const auto close = line.rfind(')');  // the command name may hold spaces and parentheses
    if (close == std::string::npos) continue;
    std::istringstream rest(line.substr(close + 1));
    char state = 0;
    long ppid = 0;
    if (rest >> state >> ppid) out[static_cast<pid_t>(std::atol(n.c_str()))] = static_cast<pid_t>(ppid);
  }
  return out;
}

std::string find_in_path(const std::string& program) {
  const char* path = std::getenv("PATH");
  std::istringstream dirs(path != nullptr ? path : "/usr/bin:/bin");
  std::string d;
  while (std::getline(dirs, d, ':'))
    if (!d.empty() && ::access((d + "/" + program).c_str(), X_OK) == 0) return d + "/" + program;
  return "";
}

void append_line(const std::filesystem::path& log, const std::string& line) {
  std::ofstream(log, std::ios::app) << line << "\n";
}

}  // namespace

std::vector<pid_t> process_tree(pid_t pid) {
  std::vector<pid_t> tree{pid};  // the process, then its descendants, breadth first
  try {
    const auto parents = parent_pids();
    for (std::size_t i = 0; i < tree.size(); ++i)
      for (const auto& [p, pp] : parents)
        if (pp == tree[i] && p != pid) tree.push_back(p);
  } catch (const std::exception&) {  // /proc unreadable: the process alone
  }
  return tree;
}

void dump_stacks(pid_t pid, const std::filesystem::path& log) {
  try {
    const std::vector<pid_t> tree = process_tree(pid);
    const std::string gdb = find_in_path("gdb");
    if (gdb.empty()) {
      append_line(log, "twin run: no stacks of pid " + std::to_string(pid) + ": gdb is not installed");
      return;
    }
    for (const pid_t p : tree) {
      append_line(log, "twin run: stacks of pid " + std::to_string(p) + " (gdb):");
      const pid_t g = spawn_supervised({gdb, "-batch", "-nx", "-p", std::to_string(p), "-ex", "thread apply all bt"}, log);
      const auto end = SupervisedChild::Clock::now() + std::chrono::seconds(20);
      int st = 0;
      while (::waitpid(g, &st, WNOHANG) == 0) {
        if (SupervisedChild::Clock::now() >= end) {
          ::kill(g, SIGKILL);
          ::waitpid(g, &st, 0);
          append_line(log, "twin run: gdb on pid " + std::to_string(p) + " did not finish within 20 s");
          break;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
      }
    }
  } catch (const std::exception& e) {
    append_line(log, std::string("twin run: no stacks of pid ") + std::to_string(pid) + ": " + e.what());
  }
}

void SupervisedChild::terminate(double grace_s) {
  restart_pending = false;
  if (!running) return;
  ::kill(pid, SIGTERM);
  const auto t0 = Clock::now();
  const auto end = t0 + std::chrono::duration<double>(grace_s);
  while (Clock::now() < end) {
    if (poll()) {
      stop_s = std::chrono::duration<double>(Clock::now() - t0).count();
      return;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  std::fprintf(stderr, "twin run: %s did not stop within %.3g s of SIGTERM; its stacks go to %s, then SIGKILL\n",
               name.c_str(), grace_s, log.c_str());
  char within[64];
  std::snprintf(within, sizeof within, "%.3g", grace_s);
  append_line(log, "twin run: " + name + " did not stop within " + within + " s of SIGTERM; stacks follow, then SIGKILL");
  dump_stacks(pid, log);
  killed_after_grace = true;
  stop_s = std::chrono::duration<double>(Clock::now() - t0).count();
  // The whole tree: a supervisor script's child would otherwise live on, orphaned, on the run's domain.
  for (const pid_t p : process_tree(pid)) ::kill(p, SIGKILL);
  int st = 0;
  ::waitpid(pid, &st, 0);
  running = false;
  status = st;
}

SuperviseEnd supervise(std::vector<SupervisedChild>& kids, const std::vector<int>& final_statuses,
                       const RestartPolicy& policy, const std::atomic<bool>* stop,
                       const std::function<void(const std::string&)>& on_event, const std::function<void()>& tick) {
  using Clock = SupervisedChild::Clock;
  const auto t0 = Clock::now();
  SuperviseEnd end;
  auto note = [&](SupervisedChild& k, const std::string& line) {
    char at[32];
    std::snprintf(at, sizeof at, "%.1f s: ", std::chrono::duration<double>(Clock::now() - t0).count());
    k.history.push_back(at + line);
    if (on_event) on_event(k.name + " " + at + line);
  };
  while (true) {
    for (std::size_t i = 0; i < kids.size(); ++i) {
      SupervisedChild& k = kids[i];
      if (k.poll()) {
        if (i == 0 && WIFEXITED(k.status)) {
          const int st = WEXITSTATUS(k.status);
          for (int f : final_statuses)
            if (st == f) return end;
        }
        if (k.restarts >= policy.max_restarts) {
          note(k, k.describe() + "; not restarted (" + std::to_string(k.restarts) + " of " +
                      std::to_string(policy.max_restarts) + " restarts used)");
          end.gave_up = k.name + " " + k.describe() + " (" + std::to_string(k.restarts) + " restarts used)";
          return end;
        }
        const double wait_s = policy.backoff_s * std::pow(2.0, k.restarts);
        k.restart_pending = true;
        k.restart_at = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(wait_s));
        char buf[160];
        std::snprintf(buf, sizeof buf, "; restarting it in %.1f s (restart %d of at most %d)", wait_s, k.restarts + 1,
                      policy.max_restarts);
        note(k, k.describe() + buf);
      }
      if (k.restart_pending && Clock::now() >= k.restart_at) {
        ++k.restarts;
        try {
          k.start();
          note(k, "restarted (pid " + std::to_string(k.pid) + ")");
        } catch (const std::exception& e) {
          note(k, std::string("restart failed: ") + e.what());
          end.gave_up = k.name + ": " + e.what();
          return end;
        }
      }
    }
    if (stop != nullptr && stop->load()) {
      end.interrupted = true;
      return end;
    }
    if (tick) tick();
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
}

}  // namespace scantwin::monitor
