// `designer design` with a cascade (issue 20): the flags, filter.json's "cascade" (strict reader), exit codes.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <sys/wait.h>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "twin/io/data_files.h"

namespace fs = std::filesystem;

namespace {
const std::string kCase = std::string(SCANTWIN_TEST_DATA) + "/public_paperlike/";

struct CascadeRun {
  int rc = 0;
  std::string err;
  std::string out_json;
};

CascadeRun design(const std::string& extra, const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("scantwin_cascade_cli_" + std::to_string(getpid()));
  fs::create_directories(dir);
  const fs::path out = dir / (name + ".json"), err = dir / (name + ".err");
  const std::string cmd = std::string(SCANTWIN_DESIGNER_EXE) + " design --plant " + kCase + "plant.csv --controller " +
                          kCase + "controller.csv --errors " + kCase + "errors.csv --config " + kCase +
                          "design.yaml --report none --out " + out.string() + " " + extra + " 2> " + err.string();
  CascadeRun r;
  const int status = std::system(cmd.c_str());
  r.rc = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream e(err);
  std::stringstream ss;
  ss << e.rdbuf();
  r.err = ss.str();
  r.out_json = fs::exists(out) ? out.string() : "";
  return r;
}
}  // namespace

TEST(DesignerCascadeCli, TwoPeaksAndALeadOnX) {
  const CascadeRun r = design("--axis x --filters 2 --tune-omega --compensator", "x2");
  ASSERT_EQ(r.rc, 0) << r.err;
  const scantwin::io::FilterResultFile f = scantwin::io::read_filter_json(r.out_json);  // the strict reader
  ASSERT_TRUE(f.feasible);
  const nlohmann::json& c = f.extra.at("cascade").at("x");
  ASSERT_EQ(c.size(), 3u);
  int peaks = 0, leads = 0;
  for (const auto& s : c) {
    if (s.at("kind") == "peak") {
      ++peaks;
      EXPECT_GT(s.at("omega_rad_s").get<double>(), 0.0);
    } else {
      EXPECT_EQ(s.at("kind"), "lead");
      ++leads;
      EXPECT_GT(s.at("w_p_rad_s").get<double>(), 0.0);
    }
  }
  EXPECT_EQ(peaks, 2);
  EXPECT_EQ(leads, 1);
  // The single-filter keys hold the first section.
  EXPECT_DOUBLE_EQ(f.filter.omega_rad_s, c[0].at("omega_rad_s").get<double>());
  EXPECT_DOUBLE_EQ(f.filter.rho, c[0].at("rho").get<double>());
  EXPECT_TRUE(f.extra.at("mimo").at("stable").get<bool>());
  // The whole cascade's eq. 29 prediction beats the paper's filter (25.5 count) by more than 40 %.
  EXPECT_LT(f.predicted_rms.at("x").with, 0.6 * 25.5);
}

TEST(DesignerCascadeCli, BadFlagsExitTwoWithOneLine) {
  for (const std::string& flags : {std::string("--axis x --filters 7"), std::string("--axis x --filters two"),
                                   std::string("--axis x,x"), std::string("--axis x,q")}) {
    const CascadeRun r = design(flags, "bad");
    EXPECT_EQ(r.rc, 2) << flags;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_NE(r.err.find("--"), std::string::npos) << r.err;
  }
}

TEST(DesignerCascadeCli, DefaultWritesNoCascadeKey) {
  const CascadeRun r = design("--axis x", "plain");
  ASSERT_EQ(r.rc, 0) << r.err;
  const scantwin::io::FilterResultFile f = scantwin::io::read_filter_json(r.out_json);
  EXPECT_FALSE(f.extra.contains("cascade"));
  EXPECT_FALSE(f.extra.contains("mimo"));
}
