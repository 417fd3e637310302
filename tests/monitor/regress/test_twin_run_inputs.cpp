// `twin run` checks its flags and input files before it starts a process or creates a run folder:
// every bad input is exit 2 with one line naming the flag or FILE:LINE, and nothing is left behind.
// (No DDS: nothing is started.)
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

namespace fs = std::filesystem;

namespace {

struct Outcome {
  int rc = -1;
  std::string err, out;
};

fs::path scratch(const std::string& name) {
  const fs::path p = fs::path(::testing::TempDir()) / ("twin_run_inputs_" + name);
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// Runs `twin run ARGS` in `dir` (so a default runs/ folder would appear there).
Outcome twin_run(const fs::path& dir, const std::string& args) {
  const std::string cmd = "cd '" + dir.string() + "' && '" + SCANTWIN_TWIN_EXE + "' run " + args + " > stdout.txt 2> stderr.txt";
  const int st = std::system(cmd.c_str());
  Outcome o;
  o.rc = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  o.err = slurp(dir / "stderr.txt");
  o.out = slurp(dir / "stdout.txt");
  fs::remove(dir / "stderr.txt");
  fs::remove(dir / "stdout.txt");
  return o;
}

void expect_refused(const fs::path& dir, const Outcome& o, const std::string& names) {
  EXPECT_EQ(o.rc, 2) << o.err;
  EXPECT_EQ(std::count(o.err.begin(), o.err.end(), '\n'), 1) << o.err;
  EXPECT_NE(o.err.find(names), std::string::npos) << o.err;
  EXPECT_EQ(o.out, "");
  EXPECT_FALSE(fs::exists(dir / "runs")) << "a run folder was created";
  EXPECT_FALSE(fs::exists(dir / "run")) << "the --run-dir folder was created";
}

const std::string kScenario = std::string(SCANTWIN_SOURCE_DIR) + "/scenarios/paper_x_axis.yaml";

}  // namespace

TEST(TwinRunInputs, BadSpeedIsExitTwoBeforeAnythingStarts) {
  const fs::path d = scratch("speed");
  expect_refused(d, twin_run(d, "'" + kScenario + "' --speed foo"), "--speed");
  expect_refused(d, twin_run(d, "'" + kScenario + "' --speed -1 --run-dir run"), "--speed");
  expect_refused(d, twin_run(d, "'" + kScenario + "' --speed 2x"), "--speed");
}

TEST(TwinRunInputs, MalformedScenarioIsExitTwoWithFileAndLine) {
  const fs::path d = scratch("scenario");
  std::ofstream(d / "bad.yaml") << "seed: 1\ncontrol_rate_hz: 10000\nscan:\n  velocity_m_s: fast\n";
  expect_refused(d, twin_run(d, "bad.yaml --run-dir run"), "bad.yaml:4:");
  std::ofstream(d / "syntax.yaml") << "seed: 1\n  control_rate_hz: [\n";
  expect_refused(d, twin_run(d, "syntax.yaml"), "syntax.yaml:");
}

TEST(TwinRunInputs, BadDesignConfigIsExitTwoWithFileAndLine) {
  const fs::path d = scratch("design");
  std::ofstream(d / "design.yaml") << "gm_db: 4\nno_such_key: 1\n";
  expect_refused(d, twin_run(d, "'" + kScenario + "' --design-config design.yaml"), "design.yaml:2:");
  expect_refused(d, twin_run(d, "'" + kScenario + "' --design-config missing.yaml --run-dir run"), "missing.yaml");
}

TEST(TwinRunInputs, RunDirThatIsAFileIsExitTwoAndTheFileIsKept) {
  const fs::path d = scratch("rundir_file");
  std::ofstream(d / "afile") << "keep\n";
  const Outcome o = twin_run(d, "'" + kScenario + "' --run-dir afile");
  expect_refused(d, o, "--run-dir afile");
  EXPECT_EQ(slurp(d / "afile"), "keep\n");
}

namespace {
// Children that exit at once: the run folder is claimed and written, nothing talks DDS.
const std::string kNoChildren = " --no-expectations --grace 1 --stage-sim /bin/true --designer /bin/true --monitor /bin/true";

int count_runs(const fs::path& runs) {
  int n = 0;
  for (const auto& e : fs::directory_iterator(runs)) n += fs::exists(e.path() / "commands.txt") ? 1 : 0;
  return n;
}
}  // namespace

// Two runs started in the same second had one folder (a 1-second stamp) and overwrote each other.
TEST(TwinRunFolders, RunsStartedTogetherGetTheirOwnFolders) {
  const fs::path d = scratch("together");
  const std::string one = "'" + std::string(SCANTWIN_TWIN_EXE) + "' run '" + kScenario + "'" + kNoChildren + " > /dev/null 2>&1";
  const std::string cmd = "cd '" + d.string() + "' && (" + one + " & " + one + " & " + one + " & wait)";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  ASSERT_TRUE(fs::is_directory(d / "runs"));
  EXPECT_EQ(count_runs(d / "runs"), 3);
}

// A given --run-dir may exist (setup.sh makes its parent, `twin regress` makes the folder) or not,
// but one that holds a run is refused with one line and left as it is.
TEST(TwinRunFolders, RunDirHoldingARunIsRefusedAndKept) {
  const fs::path d = scratch("taken");
  fs::create_directories(d / "out");  // as setup.sh: "$out" exists, "$out/twin" does not
  Outcome first = twin_run(d, "'" + kScenario + "' --run-dir out/twin" + kNoChildren);
  ASSERT_TRUE(fs::exists(d / "out" / "twin" / "commands.txt")) << first.err;
  const std::string commands = slurp(d / "out" / "twin" / "commands.txt");
  const Outcome second = twin_run(d, "'" + kScenario + "' --run-dir out/twin" + kNoChildren);
  EXPECT_EQ(second.rc, 2) << second.err;
  EXPECT_EQ(std::count(second.err.begin(), second.err.end(), '\n'), 1) << second.err;
  EXPECT_NE(second.err.find("--run-dir out/twin: holds a run already"), std::string::npos) << second.err;
  EXPECT_EQ(second.out, "");
  EXPECT_EQ(slurp(d / "out" / "twin" / "commands.txt"), commands);
  fs::create_directories(d / "made_first" / "logs");  // as `twin regress`: an existing folder without a run
  const Outcome third = twin_run(d, "'" + kScenario + "' --run-dir made_first" + kNoChildren);
  EXPECT_NE(third.rc, 2) << third.err;
  EXPECT_TRUE(fs::exists(d / "made_first" / "commands.txt"));
}
