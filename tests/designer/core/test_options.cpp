// Options::validate and the strict design.yaml loader.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "designer/core/options.h"
#include "designer/io/design_yaml.h"
#include "test_support.h"

using namespace scantwin;
using namespace scantwin::designer;

namespace {
std::string write_yaml(const std::string& name, const std::string& text) {
  const auto p = std::filesystem::temp_directory_path() / ("scantwin_opt_" + std::to_string(::getpid()) + "_" + name + ".yaml");
  std::ofstream(p) << text;
  return p.string();
}
void expect_yaml_error(const std::string& text, std::size_t line, const std::string& needle) {
  const std::string path = write_yaml(std::to_string(std::hash<std::string>{}(text)), text);
  try {
    load_design_yaml(path);
    FAIL() << "expected an error for: " << text;
  } catch (const io::DataError& e) {
    EXPECT_EQ(e.line(), line) << e.what();
    EXPECT_EQ(e.file(), path);
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}
}  // namespace

TEST(Options, DefaultsAreThePapers) {
  const Options o;
  EXPECT_NO_THROW(o.validate());
  EXPECT_EQ(o.margins.gm_db, 4.0);
  EXPECT_EQ(o.margins.pm_deg, 20.0);
  EXPECT_EQ(o.beta, 2.0);
  EXPECT_EQ(o.rho_ini, 1e-2);
  EXPECT_EQ(o.eta_ini, 1e-3);
  EXPECT_EQ(o.alpha_stop_ratio, 1.01);
  EXPECT_FALSE(o.alpha_min.has_value());
  Options bad;
  bad.beta = 1.0;
  EXPECT_THROW(bad.validate(), std::invalid_argument);
  bad = Options{};
  bad.eta_ini = 0.02;  // beta eta > rho: the initial point violates eq. 22
  EXPECT_THROW(bad.validate(), std::invalid_argument);
}

TEST(Options, LoadsThePublicDesignYaml) {
  const Options o = load_design_yaml(testing_support::kCaseDir + "design.yaml");
  ASSERT_TRUE(o.alpha_min && o.alpha_max);
  EXPECT_EQ(*o.alpha_min, 0.01);
  EXPECT_EQ(*o.alpha_max, 1.0);
  EXPECT_EQ(o.gershgorin_band[1], 2.0);
}

TEST(Options, JsonIsValidYaml) {
  const Options o = load_design_yaml(write_yaml("json", R"({"gm_db": 6, "pm_deg": 30, "gershgorin_band": [0.4, 2.5]})"));
  EXPECT_EQ(o.margins.gm_db, 6.0);
  EXPECT_EQ(o.gershgorin_band[0], 0.4);
}

TEST(Options, StrictErrorsNameFileLineAndKey) {
  expect_yaml_error("gm_db: 4\nfoo: 1\n", 2, "unknown key 'foo'");
  expect_yaml_error("gm_db: 4\nbeta: 0.5\n", 2, "key 'beta'");
  expect_yaml_error("pm_deg: abc\n", 1, "not a number");
  expect_yaml_error("gershgorin_band: [2.0]\n", 1, "two numbers");
  expect_yaml_error("alpha_stop_ratio: 1.0\n", 1, "alpha_stop_ratio");
  expect_yaml_error("gm_db: [1, 2\n", 2, "YAML syntax error");  // yaml-cpp marks where it gave up
  expect_yaml_error("- 1\n- 2\n", 1, "mapping");
  try {
    load_design_yaml("/nonexistent/design.yaml");
    FAIL();
  } catch (const io::DataError& e) {
    EXPECT_EQ(e.line(), 0u);
  }
}

TEST(Options, CrossKeyChecksUseTheCombinedSettings) {
  // rho_ini first, then eta_ini: valid together although rho_ini alone violates eq. 22 with the default eta_ini.
  const Options o = load_design_yaml(write_yaml("order", "rho_ini: 0.001\neta_ini: 0.0001\n"));
  EXPECT_EQ(o.rho_ini, 0.001);
  expect_yaml_error("alpha_min: 2\nalpha_max: 1\n", 2, "key 'alpha_max'");
  expect_yaml_error("beta: 3\nbeta: 4\n", 2, "given twice");
}

TEST(Options, GlobalSeedIsABoolean) {
  EXPECT_TRUE(Options{}.global_seed);
  EXPECT_FALSE(load_design_yaml(write_yaml("seed_off", "global_seed: false\n")).global_seed);
  EXPECT_TRUE(load_design_yaml(write_yaml("seed_on", "gm_db: 4\nglobal_seed: true\n")).global_seed);
  expect_yaml_error("gm_db: 4\nglobal_seed: 1\n", 2, "key 'global_seed': expected true or false");
  expect_yaml_error("global_seed: [true]\n", 1, "expected true or false");
}

// Values that overflow (gm_db 6000 -> g_m = inf: an internal error in the CCP) or never
// end (ccp_max_iterations 1e9 with ccp_tol 1e-300: a hang) are out of range, naming the key's line.
TEST(Options, BoundsThatKeepTheDesignFiniteAndTerminating) {
  expect_yaml_error("pm_deg: 20\ngm_db: 6000\n", 2, "key 'gm_db': gm_db must be in (0, 40] dB");
  expect_yaml_error("ccp_max_iterations: 1000000000\nccp_tol: 1e-6\n", 1,
                    "key 'ccp_max_iterations': ccp_max_iterations must be in [1, 1000]");
  expect_yaml_error("ccp_tol: 1e-300\n", 1, "key 'ccp_tol': ccp_tol must be in [1e-14, 1)");
  EXPECT_EQ(load_design_yaml(write_yaml("bounds_ok", "gm_db: 40\nccp_tol: 1e-14\nccp_max_iterations: 1000\n")).ccp_max_iterations,
            1000);
  Options o;
  o.max_bisection_steps = kMaxBisectionSteps + 1;
  EXPECT_THROW(o.validate(), std::invalid_argument);
  o = Options{};
  o.max_bracket_doublings = kMaxBracketDoublings + 1;
  EXPECT_THROW(o.validate(), std::invalid_argument);
}

// A key that is a list (`? [gm_db]`) reached yaml-cpp's bad conversion (exit 1).
TEST(Options, KeyThatIsNotAPlainNameIsAnError) {
  expect_yaml_error("? [gm_db]\n: 4\n", 1, "a key must be a plain name");
  expect_yaml_error("beta: 2\n? {a: 1}\n: 4\n", 2, "a key must be a plain name");
}

// A second YAML document (gm_db 5, an unknown key) was ignored silently.
TEST(Options, SecondYamlDocumentIsAnError) {
  expect_yaml_error("gm_db: 4.0\nbeta: 2.0\n---\ngm_db: 5.0\nbogus_key: 1\n", 4, "a second YAML document");
}

// A directory gave "internal error: basic_filebuf::underflow" (exit 1).
TEST(Options, DirectoryIsNamedAsSuch) {
  const auto d = std::filesystem::temp_directory_path() / ("scantwin_opt_dir_" + std::to_string(::getpid()));
  std::filesystem::create_directories(d);
  try {
    load_design_yaml(d.string());
    FAIL();
  } catch (const io::DataError& e) {
    EXPECT_EQ(std::string(e.what()), d.string() + ":0: is a directory, not a file");
  }
  std::filesystem::remove(d);
}

// The line of each key, for the CLI's messages about peak_band_hz.
TEST(Options, ReportsTheLineOfEachKey) {
  KeyLines lines;
  load_design_yaml(write_yaml("lines", "gm_db: 4\n\npeak_band_hz: [600, 700]\n"), {}, &lines);
  EXPECT_EQ(lines.at("gm_db"), 1u);
  EXPECT_EQ(lines.at("peak_band_hz"), 3u);
}
