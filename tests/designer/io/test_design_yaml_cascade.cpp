// design.yaml's cascade keys (issue 20): parsed into Options::cascade, bad values name key and line.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>

#include "designer/io/design_yaml.h"
#include "twin/io/data_files.h"

using namespace scantwin;
using namespace scantwin::designer;

namespace {
std::string write_yaml(const std::string& name, const std::string& text) {
  const auto dir = std::filesystem::temp_directory_path() / ("scantwin_yaml_cascade_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  const auto p = dir / name;
  std::ofstream(p) << text;
  return p.string();
}
std::string error_of(const std::string& text) {
  try {
    load_design_yaml(write_yaml("bad.yaml", text));
  } catch (const io::DataError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(DesignYamlCascade, KeysReachTheOptions) {
  const Options o = load_design_yaml(write_yaml(
      "ok.yaml", "filters: 3\ntune_omega: true\nomega_band: 0.08\ncompensator: true\ncompensator_band: [0.1, 8]\n"
                 "compensator_max_ratio: 4\ncascade_max_sweeps: 5\ncascade_joint_min_gain: 0\nparallel_axes: false\n"));
  EXPECT_EQ(o.cascade.filters, 3);
  EXPECT_TRUE(o.cascade.tune_omega);
  EXPECT_DOUBLE_EQ(o.cascade.omega_band, 0.08);
  EXPECT_TRUE(o.cascade.compensator);
  EXPECT_DOUBLE_EQ(o.cascade.compensator_band[0], 0.1);
  EXPECT_DOUBLE_EQ(o.cascade.compensator_band[1], 8.0);
  EXPECT_DOUBLE_EQ(o.cascade.compensator_max_ratio, 4.0);
  EXPECT_EQ(o.cascade.max_sweeps, 5);
  EXPECT_EQ(o.cascade.joint_min_gain, 0.0);
  EXPECT_FALSE(o.parallel_axes);
  EXPECT_TRUE(load_design_yaml(write_yaml("par.yaml", "gm_db: 4\n")).parallel_axes);
  EXPECT_EQ(load_design_yaml(write_yaml("auto.yaml", "filters: auto\n")).cascade.filters, 0);
  EXPECT_FALSE(load_design_yaml(write_yaml("none.yaml", "gm_db: 4\n")).cascade.enabled());
}

TEST(DesignYamlCascade, BadValuesNameKeyAndLine) {
  EXPECT_NE(error_of("gm_db: 4\nfilters: 9\n").find(":2: key 'filters'"), std::string::npos);
  EXPECT_NE(error_of("filters: two\n").find("key 'filters'"), std::string::npos);
  EXPECT_NE(error_of("tune_omega: yes\n").find("key 'tune_omega'"), std::string::npos);
  EXPECT_NE(error_of("omega_band: 0.7\n").find("key 'omega_band'"), std::string::npos);
  // "compensator_max_ratio" is named, not the shorter key "compensator" that its message also contains.
  EXPECT_NE(error_of("compensator: true\ncompensator_max_ratio: 0.5\n").find(":2: key 'compensator_max_ratio'"),
            std::string::npos);
  EXPECT_NE(error_of("compensator_band: [5, 1]\n").find("key 'compensator_band'"), std::string::npos);
  EXPECT_NE(error_of("gm_db: 4\ncascade_joint_min_gain: -1\n").find(":2: key 'cascade_joint_min_gain'"), std::string::npos);
  EXPECT_NE(error_of("parallel_axes: 2\n").find("key 'parallel_axes'"), std::string::npos);
}
