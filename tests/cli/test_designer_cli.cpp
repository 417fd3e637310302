// `designer` command line: exit codes, one-line errors naming file and line, no output file on bad input,
// feasible=false + exit 3 when infeasible, the solve-cbf subcommand.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <sys/wait.h>
#include <vector>

#include "twin/io/data_files.h"

namespace fs = std::filesystem;
namespace io = scantwin::io;

namespace {

const std::string kCase = std::string(SCANTWIN_TEST_DATA) + "/public_paperlike/";

struct CliRun {
  int status = -1;
  std::string out, err;
};

fs::path work_dir() {
  static const fs::path d = [] {
    std::mt19937_64 rng(777);
    fs::path p = fs::temp_directory_path() / ("scantwin_cli_" + std::to_string(rng() % 1000000));
    fs::create_directories(p);
    return p;
  }();
  return d;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

CliRun run(const std::string& args) {
  static int counter = 0;
  const fs::path o = work_dir() / ("out" + std::to_string(counter) + ".txt");
  const fs::path e = work_dir() / ("err" + std::to_string(counter++) + ".txt");
  const std::string cmd = std::string(SCANTWIN_DESIGNER_EXE) + " " + args + " >" + o.string() + " 2>" + e.string();
  const int rc = std::system(cmd.c_str());
  CliRun r;
  r.status = WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
  r.out = slurp(o);
  r.err = slurp(e);
  return r;
}

std::string design_args(const std::string& out, const std::string& plant = kCase + "plant.csv",
                        const std::string& config = kCase + "design.yaml") {
  return "design --plant " + plant + " --controller " + kCase + "controller.csv --errors " + kCase +
         "errors.csv --disturbance " + kCase + "disturbance.csv --axis x --config " + config + " --out " + out;
}

int lines(const std::string& s) {
  int n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

}  // namespace

TEST(DesignerCli, HelpDocumentsEveryFlag) {
  const CliRun r = run("design --help");
  EXPECT_EQ(r.status, 0);
  for (const char* flag : {"--plant", "--controller", "--errors", "--disturbance", "--axis", "--omega", "--config",
                           "--export-cbf", "--out", "--report"})
    EXPECT_NE(r.out.find(flag), std::string::npos) << flag;
  EXPECT_NE(r.out.find("1.01"), std::string::npos);  // defaults are documented
  EXPECT_EQ(run("--help").status, 0);
}

TEST(DesignerCli, DesignsThePublicCase) {
  const std::string out = (work_dir() / "ok.json").string();
  const CliRun r = run(design_args(out));
  ASSERT_EQ(r.status, 0) << r.err;
  const io::FilterResultFile f = io::read_filter_json(out);  // strict reader of the data format
  EXPECT_TRUE(f.feasible);
  EXPECT_EQ(f.axis, "x");
  EXPECT_GE(f.alpha, 0.97 * 0.06484914128593271);
  EXPECT_NEAR(f.omega_rad_s, 41.0421, 1e-3);
  EXPECT_NEAR(f.predicted_rms.at("x").without, 98.57, 0.05 * 98.57);
  EXPECT_NEAR(f.predicted_rms.at("x").with, 25.49, 0.05 * 25.49);
  EXPECT_TRUE(f.extra.contains("iterations"));
  EXPECT_TRUE(f.extra.contains("margins"));
}

TEST(DesignerCli, BadFlagsExitTwoWithoutOutput) {
  const std::string out = (work_dir() / "badflag.json").string();
  for (const std::string& args :
       {design_args(out) + " --axis q", design_args(out) + " --omega -3", design_args(out) + " --bogus 1",
        std::string("design --plant x.csv --out ") + out, design_args(out) + " --report loud"}) {
    const CliRun r = run(args);
    EXPECT_EQ(r.status, 2) << args << "\n" << r.err;
    EXPECT_EQ(lines(r.err), 1) << r.err;
    EXPECT_FALSE(fs::exists(out)) << args;
  }
  EXPECT_EQ(run("").status, 2);  // no subcommand
}

TEST(DesignerCli, BadFilesExitTwoNamingFileAndLine) {
  const std::string out = (work_dir() / "badfile.json").string();
  // A plant with a non-finite value in the third data row.
  const fs::path bad = work_dir() / "plant_nan.csv";
  {
    std::ifstream in(kCase + "plant.csv");
    std::ofstream o(bad);
    std::string line;
    int n = 0, data = 0, bad_line = 0;
    while (std::getline(in, line)) {
      ++n;
      if (!line.empty() && line[0] != '#' && line.rfind("freq_hz", 0) != 0 && ++data == 3) {
        std::vector<std::string> fields;
        std::stringstream ss(line);
        for (std::string f; std::getline(ss, f, ',');) fields.push_back(f);
        fields[1] = "nan";
        line.clear();
        for (std::size_t i = 0; i < fields.size(); ++i) line += (i ? "," : "") + fields[i];
        bad_line = n;
      }
      o << line << "\n";
    }
    o.close();
    const CliRun r = run(design_args(out, bad.string()));
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_EQ(lines(r.err), 1) << r.err;
    EXPECT_EQ(r.err.rfind(bad.string() + ":" + std::to_string(bad_line) + ": ", 0), 0u) << r.err;
    EXPECT_NE(r.err.find("non-finite"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(out));
  }
  {
    const CliRun r = run(design_args(out, "/nonexistent/plant.csv"));
    EXPECT_EQ(r.status, 2);
    EXPECT_NE(r.err.find("/nonexistent/plant.csv:0:"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(out));
  }
  {
    const fs::path yaml = work_dir() / "bad.yaml";
    std::ofstream(yaml) << "gm_db: 4\nfrobnicate: 2\n";
    const CliRun r = run(design_args(out, kCase + "plant.csv", yaml.string()));
    EXPECT_EQ(r.status, 2);
    EXPECT_EQ(r.err.rfind(yaml.string() + ":2: unknown key 'frobnicate'", 0), 0u) << r.err;
    EXPECT_FALSE(fs::exists(out));
  }
}

TEST(DesignerCli, InfeasibleExitsThreeAndWritesFeasibleFalse) {
  const std::string out = (work_dir() / "infeasible.json").string();
  const fs::path yaml = work_dir() / "absurd.yaml";
  std::ofstream(yaml) << "gm_db: 20\npm_deg: 80\n";
  const CliRun r = run(design_args(out, kCase + "plant.csv", yaml.string()));
  EXPECT_EQ(r.status, 3) << r.err;
  EXPECT_EQ(lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("infeasible"), std::string::npos);
  const io::FilterResultFile f = io::read_filter_json(out);
  EXPECT_FALSE(f.feasible);
}

TEST(DesignerCli, ExportsCbfAndSolvesIt) {
  const std::string out = (work_dir() / "cbf.json").string();
  const fs::path dir = work_dir() / "cbf";
  const CliRun r = run(design_args(out) + " --export-cbf " + dir.string() + " --report none");
  ASSERT_EQ(r.status, 0) << r.err;
  const fs::path first = dir / "step000_ccp001.cbf";
  ASSERT_TRUE(fs::exists(first));
  const CliRun s = run("solve-cbf " + first.string() + " --json");
  EXPECT_EQ(s.status, 0) << s.err;
  EXPECT_NE(s.out.find("{"), std::string::npos);
  const CliRun bad = run("solve-cbf /nonexistent.cbf");
  EXPECT_EQ(bad.status, 2);
}
