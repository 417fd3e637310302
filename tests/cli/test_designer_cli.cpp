// `designer` command line: exit codes, one-line errors naming file and line, no output file on bad input,
// feasible=false + exit 3 when infeasible, the solve-cbf subcommand (summary, --json, --tol, --verbose, limit).
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <sys/wait.h>
#include <unistd.h>
#include <vector>

#include <nlohmann/json.hpp>

#include "twin/io/data_files.h"

namespace fs = std::filesystem;
namespace io = scantwin::io;

namespace {

const std::string kCase = std::string(SCANTWIN_TEST_DATA) + "/public_paperlike/";

struct CliRun {
  int status = -1;
  std::string out, err;
};

// One directory per test process: ctest runs each test as its own process, several at once (-j), and
// run() numbers its output files from 0 in every process (a shared directory mixed up their outputs).
fs::path work_dir() {
  static const fs::path d = [] {
    fs::path p = fs::temp_directory_path() / ("scantwin_cli_" + std::to_string(::getpid()));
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

// solve-cbf's settings flags on the CVXOPT user guide's SOCP example (optimum -38.346368, x = (-5.0143,
// -5.7668, -8.5216), CVXOPT's own printout): the summary, a looser tolerance, the iteration log, the limit.
namespace {
const std::string kCvxopt = std::string(SCANTWIN_TEST_DATA) + "/socp/cvxopt_socp_example.cbf";
nlohmann::json parse_one_object(const std::string& out) {
  // The whole of stdout is one JSON object (nothing else on stdout).
  return nlohmann::json::parse(out);
}
}  // namespace

TEST(DesignerCli, SolveCbfReportsResidualsAndTheKnownOptimum) {
  const CliRun t = run("solve-cbf " + kCvxopt);
  ASSERT_EQ(t.status, 0) << t.err;
  for (const char* key : {"status           solved", "dual objective", "primal residual", "dual residual", "relative gap",
                          "linear solves", "3 variables, 0 equalities, 7 cone rows"})
    EXPECT_NE(t.out.find(key), std::string::npos) << key << "\n" << t.out;
  const CliRun j = run("solve-cbf " + kCvxopt + " --json");
  ASSERT_EQ(j.status, 0) << j.err;
  const nlohmann::json r = parse_one_object(j.out);
  EXPECT_EQ(r.at("status"), "solved");
  EXPECT_NEAR(r.at("objective").get<double>(), -38.346368, 1e-5);
  EXPECT_NEAR(r.at("dual_objective").get<double>(), -38.346368, 1e-5);
  const std::vector<double> x = r.at("x").get<std::vector<double>>();
  ASSERT_EQ(x.size(), 3u);
  EXPECT_NEAR(x[0], -5.0143, 1e-3);
  EXPECT_NEAR(x[1], -5.7668, 1e-3);
  EXPECT_NEAR(x[2], -8.5216, 1e-3);
  EXPECT_LE(r.at("primal_residual").get<double>(), 1e-8);
  EXPECT_LE(r.at("dual_residual").get<double>(), 1e-8);
  EXPECT_EQ(r.at("feastol").get<double>(), 1e-8);
}

TEST(DesignerCli, SolveCbfLooserToleranceStopsNoLaterOnTheSameIterates) {
  const CliRun tight = run("solve-cbf " + kCvxopt + " --json");
  const CliRun loose = run("solve-cbf " + kCvxopt + " --json --tol 1e-6");
  ASSERT_EQ(tight.status, 0) << tight.err;
  ASSERT_EQ(loose.status, 0) << loose.err;
  const nlohmann::json a = parse_one_object(tight.out), b = parse_one_object(loose.out);
  // The tolerance enters only the stop test: the same iterates, so never more iterations.
  EXPECT_LE(b.at("iterations").get<int>(), a.at("iterations").get<int>());
  EXPECT_EQ(b.at("feastol").get<double>(), 1e-6);
  EXPECT_LE(b.at("primal_residual").get<double>(), 1e-6);
  EXPECT_LE(b.at("dual_residual").get<double>(), 1e-6);
  EXPECT_NEAR(b.at("objective").get<double>(), -38.346368, 1e-3);
}

TEST(DesignerCli, SolveCbfVerboseLogGoesToStderrWithJson) {
  const CliRun v = run("solve-cbf " + kCvxopt + " --json --verbose");
  ASSERT_EQ(v.status, 0) << v.err;
  const nlohmann::json r = parse_one_object(v.out);  // stdout is still exactly one JSON object
  // Header + one line per iterate 0 .. iterations on stderr.
  EXPECT_NE(v.err.find("pcost"), std::string::npos) << v.err;
  EXPECT_EQ(lines(v.err), r.at("iterations").get<int>() + 2) << v.err;
  const CliRun t = run("solve-cbf " + kCvxopt + " --verbose");
  ASSERT_EQ(t.status, 0) << t.err;
  EXPECT_LT(t.out.find("pcost"), t.out.find("status           solved")) << t.out;  // log before the summary
  EXPECT_TRUE(t.err.empty()) << t.err;
}

TEST(DesignerCli, SolveCbfIterationLimitIsAStatusAndBadSettingsAreOneLine) {
  const CliRun lim = run("solve-cbf " + kCvxopt + " --json --max-iterations 3");
  EXPECT_EQ(lim.status, 3) << lim.err;
  const nlohmann::json r = parse_one_object(lim.out);
  EXPECT_EQ(r.at("status"), "max_iterations");
  EXPECT_EQ(r.at("iterations").get<int>(), 3);
  for (const char* bad : {"--tol 0", "--tol -1e-6", "--tol 1", "--tol nan", "--tol abc", "--max-iterations -1",
                          "--max-iterations 2.5"}) {
    const CliRun b = run("solve-cbf " + kCvxopt + " " + bad);
    EXPECT_EQ(b.status, 2) << bad << ": " << b.err;
    EXPECT_EQ(lines(b.err), 1) << bad << ": " << b.err;
    EXPECT_TRUE(b.out.empty()) << bad << ": " << b.out;
    const std::string flag = std::string(bad).substr(0, std::string(bad).find(' '));
    EXPECT_NE(b.err.find(flag), std::string::npos) << bad << ": " << b.err;
  }
}
