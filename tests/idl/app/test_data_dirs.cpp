// Where the executables find the DDS profile and the scenarios at run time (idl/app/data_dirs.h):
// the environment first, a variable that names nothing is an error, the build tree's files only from
// the build tree, bare scenario names from the data folder. Real files in a temporary folder.
#include <gtest/gtest.h>
#include <stdlib.h>

#include <filesystem>
#include <fstream>

#include "idl/app/data_dirs.h"
#include "tests/support/error_text.h"

namespace fs = std::filesystem;
using namespace scantwin::app;

namespace {

struct TempData {
  fs::path dir = fs::temp_directory_path() / ("scantwin-data-dirs-" + std::to_string(::getpid()));
  TempData() {
    fs::create_directories(dir / "scenarios");
    std::ofstream(dir / "scantwin_dds_profiles.xml") << "<profiles/>\n";
    std::ofstream(dir / "scenarios" / "mine.yaml") << "{}\n";
    ::unsetenv("SCANTWIN_DDS_PROFILES");
    ::unsetenv("SCANTWIN_DATA_DIR");
  }
  ~TempData() {
    ::unsetenv("SCANTWIN_DDS_PROFILES");
    ::unsetenv("SCANTWIN_DATA_DIR");
    fs::remove_all(dir);
  }
};

std::string error_of(const std::string& built, const std::string& tree) {
  return scantwin::test::what_of<std::runtime_error>([&] { find_dds_profiles(built, tree); });
}

}  // namespace

TEST(DataDirs, EnvironmentFirstAndMissingIsAnError) {
  TempData t;
  const std::string file = (t.dir / "scantwin_dds_profiles.xml").string();
  ::setenv("SCANTWIN_DDS_PROFILES", file.c_str(), 1);
  EXPECT_EQ(find_dds_profiles("/nonexistent/built.xml", SCANTWIN_BINARY_DIR), file);
  ::setenv("SCANTWIN_DDS_PROFILES", "/nonexistent/p.xml", 1);
  EXPECT_EQ(error_of("", ""), "SCANTWIN_DDS_PROFILES=/nonexistent/p.xml: no such file");
  ::unsetenv("SCANTWIN_DDS_PROFILES");
  ::setenv("SCANTWIN_DATA_DIR", t.dir.c_str(), 1);
  EXPECT_EQ(find_dds_profiles("", ""), file);
  ::setenv("SCANTWIN_DATA_DIR", "/nonexistent/share", 1);
  EXPECT_EQ(error_of("", ""), "SCANTWIN_DATA_DIR=/nonexistent/share: no such folder");
}

TEST(DataDirs, BuildTreeFallbackOnlyFromTheBuildTree) {
  TempData t;
  const std::string built = std::string(SCANTWIN_SOURCE_DIR) + "/idl/scantwin_dds_profiles.xml";
  // This test runs from the build tree: the source tree's profile is found.
  EXPECT_TRUE(running_from_build_tree(SCANTWIN_BINARY_DIR));
  EXPECT_EQ(find_dds_profiles(built, SCANTWIN_BINARY_DIR), built);
  // Seen as an installed copy (its build tree elsewhere): never the source tree's file, and the
  // message names where it looked.
  EXPECT_FALSE(running_from_build_tree(t.dir.string()));
  const std::string beside = (executable_dir().parent_path() / "share" / "scantwin" / "scantwin_dds_profiles.xml").string();
  EXPECT_EQ(error_of(built, t.dir.string()),
            "no DDS profile scantwin_dds_profiles.xml (looked in " + beside +
                "): set SCANTWIN_DDS_PROFILES=FILE or SCANTWIN_DATA_DIR=DIR, or pass --dds-profiles FILE");
}

TEST(DataDirs, BareScenarioNamesFromTheDataFolder) {
  TempData t;
  ::setenv("SCANTWIN_DATA_DIR", t.dir.c_str(), 1);
  const std::string mine = (t.dir / "scenarios" / "mine.yaml").string();
  EXPECT_EQ(resolve_scenario("mine", "", ""), mine);
  EXPECT_EQ(resolve_scenario("mine.yaml", "", ""), mine);
  EXPECT_EQ(resolve_scenario("./mine", "", ""), "./mine");      // a path stays a path
  EXPECT_EQ(resolve_scenario("nothing", "", ""), "nothing");    // the loader says it is missing
  ::unsetenv("SCANTWIN_DATA_DIR");
  // From the build tree, the source tree's scenarios.
  EXPECT_EQ(resolve_scenario("paper_x_axis", SCANTWIN_SOURCE_DIR, SCANTWIN_BINARY_DIR),
            std::string(SCANTWIN_SOURCE_DIR) + "/scenarios/paper_x_axis.yaml");
  EXPECT_EQ(resolve_scenario("paper_x_axis", SCANTWIN_SOURCE_DIR, t.dir.string()), "paper_x_axis");
}
