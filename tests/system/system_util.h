// What the system tests share: their run folders, files, and `twin run` as a child process.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "tests/idl/fastdds/dds_test_util.h"

namespace scantwin::net::testing {

inline const std::string kShort = std::string(SCANTWIN_TEST_DATA) + "/dds/short_scenario.yaml";

inline std::string test_name() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  return std::string(info->test_suite_name()) + "." + info->name();
}

// A new, empty folder for this test under the build tree.
inline std::filesystem::path work_dir() {
  const std::filesystem::path d = std::filesystem::path(SCANTWIN_BINARY_DIR) / "tests" / "dds" / "runs" /
                                  (test_name() + "-" + std::to_string(getpid()));
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

inline std::string read_file(const std::filesystem::path& p) {
  std::ifstream f(p);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

// Starts `twin run SCENARIO ARGS...` with this build's executables on `domain`, its output in LOG;
// its pid (<= 0: not started).
inline pid_t start_twin_run(const std::string& scenario, std::vector<std::string> args, int domain,
                            const std::filesystem::path& log) {
  std::vector<std::string> argv = {SCANTWIN_DDS_TWIN, "run", scenario, "--domain", std::to_string(domain),
                                   "--stage-sim", SCANTWIN_DDS_STAGE_SIM, "--designer", SCANTWIN_DDS_DESIGNER,
                                   "--monitor", SCANTWIN_DDS_MONITOR};
  argv.insert(argv.end(), args.begin(), args.end());
  return spawn_logged(argv, log.string());
}

}  // namespace scantwin::net::testing
