// `twin run`'s stop of its children (monitor/launcher/supervise.h): how long a stop took, and a
// child that ignores SIGTERM leaves its threads' stacks (and its descendants') in its log before
// the SIGKILL, so a run that fails "a process did not stop cleanly" says where it hung.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <signal.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

#include "monitor/launcher/supervise.h"

namespace scantwin::monitor {
namespace {

namespace fs = std::filesystem;

std::string read_all(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

fs::path fresh_log(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("scantwin_supervise_" + std::to_string(::getpid()) + "_" + name + ".log");
  fs::remove(p);
  return p;
}

bool have_gdb() { return std::system("command -v gdb >/dev/null 2>&1") == 0; }

// Starts `/bin/sh -c script` as a supervised child and waits until it has written "ready" to its
// log (it runs its script by then).
SupervisedChild start_script(const std::string& name, const std::string& script) {
  SupervisedChild k;
  k.name = name;
  k.args = {"/bin/sh", "-c", script};
  k.log = fresh_log(name);
  k.start();
  for (int i = 0; i < 200 && read_all(k.log).find("ready") == std::string::npos; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(25));
  std::this_thread::sleep_for(std::chrono::milliseconds(100));  // the line complete
  EXPECT_NE(read_all(k.log).find("ready"), std::string::npos) << read_all(k.log);
  return k;
}

TEST(Supervise, AChildThatStopsOnSigtermReportsHowLongItTook) {
  SupervisedChild k = start_script("sleeper", "echo ready; exec sleep 30");
  k.terminate(10.0);
  EXPECT_FALSE(k.running);
  EXPECT_FALSE(k.killed_after_grace);
  EXPECT_TRUE(WIFSIGNALED(k.status));
  EXPECT_EQ(WTERMSIG(k.status), SIGTERM);
  EXPECT_GE(k.stop_s, 0.0);
  EXPECT_LT(k.stop_s, 10.0);
  EXPECT_EQ(read_all(k.log).find("did not stop"), std::string::npos);
  fs::remove(k.log);
}

TEST(Supervise, AChildThatIgnoresSigtermGetsItsStacksAndItsChildrensLoggedThenTheWholeTreeIsKilled) {
  // The shell ignores SIGTERM and waits for a grandchild that ignores it too (as the regress
  // supervisor script holds the designer): both must appear in the log.
  SupervisedChild k = start_script("stubborn", "trap '' TERM; sleep 300 & echo ready $!; wait");
  const pid_t shell = k.pid;
  const pid_t sleeper = static_cast<pid_t>(std::stol(read_all(k.log).substr(6)));
  k.terminate(0.5);
  EXPECT_FALSE(k.running);
  EXPECT_TRUE(k.killed_after_grace);
  EXPECT_TRUE(WIFSIGNALED(k.status));
  EXPECT_EQ(WTERMSIG(k.status), SIGKILL);
  EXPECT_GE(k.stop_s, 0.5);
  const std::string log = read_all(k.log);
  EXPECT_NE(log.find("stubborn did not stop within 0.5 s of SIGTERM"), std::string::npos) << log;
  EXPECT_NE(log.find("stacks of pid " + std::to_string(shell)), std::string::npos) << log;
  if (have_gdb()) {
    // Two processes (the shell and its sleep), each attached by gdb: each has a frame #0.
    std::size_t headers = 0, frames = 0;
    for (std::size_t at = 0; (at = log.find("twin run: stacks of pid ", at)) != std::string::npos; ++at) ++headers;
    for (std::size_t at = 0; (at = log.find("\n#0 ", at)) != std::string::npos; ++at) ++frames;
    EXPECT_EQ(headers, 2u) << log;
    EXPECT_GE(frames, 2u) << log;
  } else {
    EXPECT_NE(log.find("gdb is not installed"), std::string::npos) << log;
  }
  // The SIGKILL went to the whole tree: the grandchild is gone too (not left running, orphaned).
  bool gone = false;
  for (int i = 0; i < 100 && !gone; ++i) {
    gone = ::kill(sleeper, 0) != 0 || read_all("/proc/" + std::to_string(sleeper) + "/stat").find(") Z") != std::string::npos;
    if (!gone) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  EXPECT_TRUE(gone) << "pid " << sleeper << " still runs";
  ::kill(sleeper, SIGKILL);
  fs::remove(k.log);
}

}  // namespace
}  // namespace scantwin::monitor
