// design.yaml's keys for the running designer (`designer serve`): axes, cascade_gone_fraction,
// cascade_redesign_margin into Options::running; bad values name key and line.
#include <gtest/gtest.h>

#include <string>

#include "designer/io/design_yaml.h"
#include "twin/io/data_files.h"

using namespace scantwin;
using namespace scantwin::designer;

namespace {
std::string error_of(const std::string& text) {
  try {
    parse_design_yaml_text(text, "d.yaml");
  } catch (const io::DataError& e) {
    return e.what();
  }
  return "(accepted)";
}
}  // namespace

TEST(DesignYamlRunning, KeysReachTheOptions) {
  const Options o = parse_design_yaml_text("axes: [x, ty]\ncascade_gone_fraction: 0.2\ncascade_redesign_margin: 0\n", "d.yaml");
  EXPECT_EQ(o.running.axes, (std::vector<int>{0, 5}));
  EXPECT_EQ(*o.running.cascade_gone_fraction, 0.2);
  EXPECT_EQ(*o.running.cascade_redesign_margin, 0.0);
  const Options d = parse_design_yaml_text("gm_db: 6\n", "d.yaml");
  EXPECT_TRUE(d.running.axes.empty());
  EXPECT_FALSE(d.running.cascade_gone_fraction);
  EXPECT_FALSE(d.running.cascade_redesign_margin);
}

TEST(DesignYamlRunning, BadValuesNameTheKeyAndLine) {
  EXPECT_NE(error_of("gm_db: 6\naxes: [x, q]\n").find(":2: key 'axes': expected axis names x y tz z tx ty"),
            std::string::npos)
      << error_of("gm_db: 6\naxes: [x, q]\n");
  EXPECT_NE(error_of("axes: x\n").find("key 'axes': expected a non-empty list of axes"), std::string::npos);
  EXPECT_NE(error_of("axes: []\n").find("key 'axes': expected a non-empty list of axes"), std::string::npos);
  EXPECT_NE(error_of("axes: [y, y]\n").find("key 'axes': axes: an axis given twice"), std::string::npos)
      << error_of("axes: [y, y]\n");
  EXPECT_NE(error_of("cascade_gone_fraction: 1.5\n").find(":1: key 'cascade_gone_fraction': cascade_gone_fraction must be in (0, 1)"),
            std::string::npos)
      << error_of("cascade_gone_fraction: 1.5\n");
  EXPECT_NE(error_of("cascade_redesign_margin: -0.1\n").find("key 'cascade_redesign_margin'"), std::string::npos);
}
