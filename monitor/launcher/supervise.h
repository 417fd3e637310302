// Supervision of `twin run`'s children (issue 19): each child is started so that it dies with the
// launcher (PR_SET_PDEATHSIG: SIGTERM when the launcher ends, however it ends, so a SIGKILL of the
// launcher orphans nothing and the monitor still writes its report), and a child that ends while
// the run goes on is restarted with the same command, at most `max_restarts` times, after a backoff
// that doubles (1 s, 2 s, 4 s by default). Each restart is reported (stdout, RUN/summary.txt).
// Catching up is the children's part: the designer and a restarted monitor get the FRF and the
// running filter set from TRANSIENT_LOCAL; the monitor continues its record (--resume); stage_sim
// resumes from its state file (--state) with the filter set it had accepted.
#pragma once

#include <sys/types.h>

#include <atomic>
#include <chrono>
#include <functional>
#include <filesystem>
#include <string>
#include <vector>

namespace scantwin::monitor {

struct RestartPolicy {
  int max_restarts = 3;     // per child; 0: no restarts (a death ends the run, exit 5)
  double backoff_s = 1.0;   // before the first restart; doubles with each further one
  void validate() const;    // throws std::invalid_argument
};

// Starts args[0] with args, stdout and stderr appended to `log`, an empty signal mask, default
// SIGINT/SIGTERM, and SIGTERM as its parent-death signal. Throws std::runtime_error naming the
// program when it cannot be started (exec failure is reported through a close-on-exec pipe).
pid_t spawn_supervised(const std::vector<std::string>& args, const std::filesystem::path& log);

struct SupervisedChild {
  using Clock = std::chrono::steady_clock;
  std::string name;
  std::vector<std::string> args;          // first start
  std::vector<std::string> restart_args;  // later starts (empty: args)
  std::filesystem::path log;
  pid_t pid = -1;
  bool running = false;
  int status = 0;                 // waitpid status of the last exit
  int restarts = 0;
  bool restart_pending = false;   // ended, waiting for its backoff
  Clock::time_point restart_at{};
  std::vector<std::string> history;  // one line per death / restart, for the summary
  double stop_s = -1.0;           // seconds from terminate()'s SIGTERM to its exit (-1: not stopped by it)
  bool killed_after_grace = false;  // terminate() had to send SIGKILL

  std::string describe() const;  // how the last exit happened, "killed by signal Killed"
  // Starts it (the first time, or again); throws std::runtime_error.
  void start();
  // Non-blocking: true when it has just exited (status set).
  bool poll();
  // SIGTERM, SIGKILL after grace_s (to it and its descendants); cancels a pending restart. Before
  // the SIGKILL, the stacks of every thread of it and of its descendants go to its log (gdb, when
  // installed), so a stop that hangs says where.
  void terminate(double grace_s);
};

// `pid` and its descendants (from /proc), the process first.
std::vector<pid_t> process_tree(pid_t pid);

// Appends to `log` the user-space stacks of every thread of `pid` and of its descendants
// (`gdb -batch`, at most ~20 s per process), or one line saying why they cannot be had. Never throws.
void dump_stacks(pid_t pid, const std::filesystem::path& log);

// How supervise() ended.
struct SuperviseEnd {
  std::string gave_up;       // "<name> <how> (N restarts used)": a child ended once more than allowed
  bool interrupted = false;  // *stop became true
};

// Waits until kids[0] (the one the run waits for) exits with one of `final_statuses`, restarting
// every child that ends otherwise (kids[0] with another status or a signal, any other child however
// it ends) per `policy`. `on_event` gets each death/restart line (also kept in the child's
// history); `tick` is called about every 100 ms.
SuperviseEnd supervise(std::vector<SupervisedChild>& kids, const std::vector<int>& final_statuses,
                       const RestartPolicy& policy, const std::atomic<bool>* stop,
                       const std::function<void(const std::string&)>& on_event, const std::function<void()>& tick);

}  // namespace scantwin::monitor
