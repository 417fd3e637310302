// `stage_sim export` (stage_sim/app/export.h and the executable): the files are read back by the strict
// io readers, the measured and model FRF share the grid, a bad scenario leaves no output.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "stage_sim/app/export.h"
#include "stage_sim/scenario/scenario_yaml.h"
#include "twin/io/data_files.h"

using namespace scantwin;
namespace fs = std::filesystem;

namespace {
twin::Scenario small_scenario() {
  twin::Scenario s = twin::default_scenario();
  s.scan.region_duration_s = 1.0;
  s.identification.period_s = 2.0;
  s.identification.skip_periods = 1;
  s.identification.measure_periods = 2;
  s.identification.grid_points = 200;
  return s;
}
fs::path fresh_dir(const std::string& name) {
  const fs::path p = fs::path(SCANTWIN_BINARY_DIR) / "test_tmp" / name;
  fs::remove_all(p);
  fs::create_directories(p.parent_path());
  return p;
}
}  // namespace

TEST(Export, WritesFilesTheReadersAccept) {
  const fs::path out = fresh_dir("export_ok");
  const twin::Scenario s = small_scenario();
  const stage_sim::ExportSummary sum = stage_sim::export_scenario(s, out.string(), false);
  EXPECT_GT(sum.rms_count[0], 0.0);
  const PlantFrf P = io::read_plant_csv((out / "plant.csv").string());
  const PlantFrf Pm = io::read_plant_csv((out / "plant_model.csv").string());
  ASSERT_EQ(P.size(), 200u);
  ASSERT_EQ(Pm.size(), 200u);
  for (std::size_t k = 0; k < P.size(); ++k) EXPECT_DOUBLE_EQ(P.freq_hz[k], Pm.freq_hz[k]);
  io::GridCheck g{&P.freq_hz, "plant.csv"};
  const ControllerFrf C = io::read_controller_csv((out / "controller.csv").string(), g);
  EXPECT_EQ(C.size(), 200u);
  const ScanRecord e = io::read_errors_csv((out / "errors.csv").string());
  ASSERT_EQ(e.regions.size(), 4u);
  for (const auto& r : e.regions) EXPECT_NEAR(r.sample_period_s, 1.0 / s.record_rate_hz, 1e-9);
  const twin::Scenario back = stage_sim::load_scenario_file((out / "scenario.resolved.yaml").string());
  EXPECT_EQ(stage_sim::resolved_scenario_yaml(back), stage_sim::resolved_scenario_yaml(s));
  // the measured x/x term is close to the model at 20 Hz (independent: analytic discretized plant)
  std::size_t k20 = 0;
  while (P.freq_hz[k20] < 20.0) ++k20;
  EXPECT_NEAR(std::abs(P.P[k20](0, 0)) / std::abs(Pm.P[k20](0, 0)), 1.0, 0.12);
  // no temporary directory left behind
  for (const auto& ent : fs::directory_iterator(out.parent_path()))
    EXPECT_EQ(ent.path().filename().string().find("export_ok.partial"), std::string::npos);
}

TEST(Export, BadScenarioWritesNothing) {
  const fs::path out = fresh_dir("export_bad");
  const fs::path yaml = out.parent_path() / "bad_scenario.yaml";
  std::ofstream(yaml) << "seed: 1\ncontrol_rate_hz: 10000\nplant:\n  mass_x_kg: -1\n";
  stage_sim::ExportOptions o;
  o.scenario_file = yaml.string();
  o.out_dir = out.string();
  o.progress = false;
  EXPECT_THROW(stage_sim::run_export(o), stage_sim::ScenarioError);
  EXPECT_FALSE(fs::exists(out));
}

TEST(Export, OutputPathThatIsAFileIsRejectedUpFront) {
  const fs::path out = fresh_dir("export_file");
  std::ofstream(out) << "not a directory\n";
  EXPECT_THROW(stage_sim::export_scenario(small_scenario(), out.string(), false), std::invalid_argument);
  std::ifstream in(out);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "not a directory");
}

// An --out that cannot be created (here under /proc) is found before the identification and the
// scan (it was found only after them, 2.3 s into a default export).
TEST(Export, OutputDirectoryThatCannotBeCreatedIsRejectedBeforeSimulating) {
  twin::Scenario s = small_scenario();
  s.identification.period_s = 40.0;  // a minute of simulation if it were run
  const auto t0 = std::chrono::steady_clock::now();
  try {
    stage_sim::export_scenario(s, "/proc/scantwin_no_such_dir/x", false);
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("--out /proc/scantwin_no_such_dir/x: cannot create"), std::string::npos)
        << e.what();
  }
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 1.0);
}

TEST(ExportCli, BadFlagAndBadFileExitTwoWithOneLine) {
  const fs::path exe = fs::path(SCANTWIN_BINARY_DIR) / "stage_sim" / "stage_sim";
  if (!fs::exists(exe)) GTEST_SKIP() << "stage_sim executable not built";
  const fs::path dir = fresh_dir("cli");
  fs::create_directories(dir);
  const std::string err = (dir / "err.txt").string();
  auto run = [&](const std::string& args) {
    const int rc = std::system((exe.string() + " " + args + " 2> " + err).c_str());
    std::ifstream in(err);
    std::string all((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    return std::make_pair(WEXITSTATUS(rc), all);
  };
  auto [rc1, msg1] = run("export --scenario x.yaml --out " + (dir / "o").string() + " --bogus");
  EXPECT_EQ(rc1, 2);
  EXPECT_EQ(std::count(msg1.begin(), msg1.end(), '\n'), 1) << msg1;
  const fs::path yaml = dir / "bad.yaml";
  std::ofstream(yaml) << "seed: 1\ncontrol_rate_hz: 10000\nscan:\n  velocity_m_s: fast\n";
  auto [rc2, msg2] = run("export --quiet --scenario " + yaml.string() + " --out " + (dir / "o").string());
  EXPECT_EQ(rc2, 2);
  EXPECT_EQ(msg2, "stage_sim: " + yaml.string() + ":4: key 'scan.velocity_m_s': expected a number, got 'fast'\n");
  EXPECT_FALSE(fs::exists(dir / "o"));
}
