// Options::validate and the strict design.yaml loader.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "designer/options.h"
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
  EXPECT_EQ(o.gm_db, 4.0);
  EXPECT_EQ(o.pm_deg, 20.0);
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
  EXPECT_EQ(o.gm_db, 6.0);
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
