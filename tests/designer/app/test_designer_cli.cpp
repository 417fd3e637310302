// `designer` command line: exit codes, one-line errors naming file and line, no output file on bad input,
// feasible=false + exit 3 when infeasible, the solve-cbf subcommand (summary, --json, --tol, --verbose, limit).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <sys/stat.h>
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
  EXPECT_NEAR(f.filter.omega_rad_s, 41.0421, 1e-3);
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

// ---- hostile input found by fuzzing: bad input is one line, exit 2, nothing written, inputs never overwritten ----
namespace {
// Copies a CSV file, setting `columns` to "0" on the data rows that `pick(row)` selects (row 0-based);
// returns the line of the first row changed (0 if none).
int copy_csv_zeroing(const std::string& src, const fs::path& dst, const std::vector<std::string>& columns,
                     const std::function<bool(int)>& pick) {
  std::ifstream in(src);
  std::ofstream o(dst);
  std::vector<int> idx;
  int n = 0, row = -1, first = 0;
  for (std::string line; std::getline(in, line);) {
    ++n;
    if (line.empty() || line[0] == '#') {
      o << line << "\n";
      continue;
    }
    std::vector<std::string> fields;
    std::stringstream ss(line);
    for (std::string f; std::getline(ss, f, ',');) fields.push_back(f);
    if (row++ < 0) {
      for (const auto& c : columns) idx.push_back(static_cast<int>(std::find(fields.begin(), fields.end(), c) - fields.begin()));
    } else if (pick(row - 1)) {
      for (int i : idx) fields.at(static_cast<std::size_t>(i)) = "0";
      if (!first) first = n;
    }
    for (std::size_t i = 0; i < fields.size(); ++i) o << (i ? "," : "") << fields[i];
    o << "\n";
  }
  return first;
}

std::string yaml_file(const std::string& name, const std::string& text) {
  const fs::path p = work_dir() / name;
  std::ofstream(p) << text;
  return p.string();
}

// Expects exit 2 with exactly one stderr line that starts with `prefix` and contains `needle`.
void expect_bad_input(const std::string& args, const std::string& prefix, const std::string& needle) {
  const CliRun r = run(args);
  EXPECT_EQ(r.status, 2) << args << "\n" << r.err;
  EXPECT_EQ(lines(r.err), 1) << r.err;
  EXPECT_EQ(r.err.rfind(prefix, 0), 0u) << r.err;
  EXPECT_NE(r.err.find(needle), std::string::npos) << r.err;
}
}  // namespace

// F9: --out equal to an input overwrote it with the filter JSON (exit 0); also --html and --export-cbf.
TEST(DesignerCli, OutputThatIsAnInputIsRefusedAndTheInputKept) {
  const fs::path plant = work_dir() / "f9_plant.csv";
  fs::copy_file(kCase + "plant.csv", plant, fs::copy_options::overwrite_existing);
  const std::string before = slurp(plant);
  const std::string other_spelling = (work_dir() / "." / "f9_plant.csv").string();
  expect_bad_input(design_args(other_spelling, plant.string()), other_spelling + ":0: --out: ",
                   "is the --plant input file");
  const fs::path link = work_dir() / "f9_link.csv";
  fs::remove(link);
  fs::create_symlink(plant, link);
  expect_bad_input(design_args(link.string(), plant.string()), link.string() + ":0: --out: ", "--plant input");
  const std::string config = yaml_file("f9_design.yaml", "gm_db: 4\n");
  const std::string out = (work_dir() / "f9_filter.json").string();
  fs::remove(out);
  expect_bad_input(design_args(out, plant.string(), config) + " --html " + config, config + ":0: --html: ",
                   "is the --config input file");
  expect_bad_input(design_args(out, plant.string(), config) + " --html " + out, out + ":0: --html: ",
                   "is also the --out output");
  expect_bad_input(design_args(out, plant.string(), config) + " --export-cbf " + plant.string(),
                   plant.string() + ":0: --export-cbf: ", "not a directory");
  const fs::path cbf_dir = work_dir() / "f9_cbf";
  fs::create_directories(cbf_dir);
  const fs::path exported_name = cbf_dir / "step000_ccp001.cbf";
  fs::copy_file(plant, exported_name, fs::copy_options::overwrite_existing);
  expect_bad_input(design_args(out, exported_name.string(), config) + " --export-cbf " + cbf_dir.string(),
                   exported_name.string() + ":0: --export-cbf: ", "would overwrite the --plant file");
  EXPECT_EQ(slurp(plant), before);
  EXPECT_EQ(slurp(config), "gm_db: 4\n");
  EXPECT_FALSE(fs::exists(out));
}

// `designer report --out` naming one of its inputs overwrote it with HTML (exit 0).
TEST(DesignerCli, ReportOutputThatIsAnInputIsRefusedAndTheInputKept) {
  const fs::path plant = work_dir() / "r_plant.csv";
  fs::copy_file(kCase + "plant.csv", plant, fs::copy_options::overwrite_existing);
  const std::string before = slurp(plant);
  const std::string filter = (work_dir() / "r_filter.json").string();
  const CliRun d = run(design_args(filter, plant.string()) + " --report none");
  ASSERT_EQ(d.status, 0) << d.err;
  const std::string filter_before = slurp(filter);
  auto report_args = [&](const std::string& out) {
    return "report --plant " + plant.string() + " --controller " + kCase + "controller.csv --errors " + kCase +
           "errors.csv --filter " + filter + " --out " + out;
  };
  expect_bad_input(report_args(plant.string()), plant.string() + ":0: --out: ", "is the --plant input file");
  expect_bad_input(report_args(filter), filter + ":0: --out: ", "is the --filter input file");
  EXPECT_EQ(slurp(plant), before);
  EXPECT_EQ(slurp(filter), filter_before);
}

// An existing special file as an output was replaced by a regular file (the atomic rename).
TEST(DesignerCli, OutputThatIsASpecialFileIsRefusedAndKept) {
  const fs::path fifo = work_dir() / "out_fifo";
  fs::remove(fifo);
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  expect_bad_input(design_args(fifo.string()), fifo.string() + ":0: --out: ",
                   "cannot write here: exists and is not a regular file");
  EXPECT_TRUE(fs::is_fifo(fifo));
  fs::remove(fifo);
}

// F2: a bad --html path gave exit 2 after filter.json had been written.
TEST(DesignerCli, BadOutputPathsAreRefusedBeforeAnythingIsWritten) {
  const fs::path dir = work_dir() / "f2_out";
  fs::create_directories(dir);
  const std::string out = (dir / "filter.json").string();
  const std::string html = (work_dir() / "no_such_dir" / "r.html").string();
  expect_bad_input(design_args(out) + " --html " + html, html + ":0: --html: cannot write here: directory ",
                   "does not exist");
  EXPECT_FALSE(fs::exists(out));
  expect_bad_input(design_args(dir.string()), dir.string() + ":0: --out: ", "is a directory");
  expect_bad_input(design_args((work_dir() / "no_such_dir" / "f.json").string()),
                   (work_dir() / "no_such_dir" / "f.json").string() + ":0: --out: ", "does not exist");
  EXPECT_TRUE(fs::is_empty(dir));
  // A good --html path: both files, and no temporary left beside them.
  const std::string good = (dir / "r.html").string();
  const CliRun r = run(design_args(out) + " --html " + good + " --report none");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NO_THROW(io::read_filter_json(out));
  EXPECT_NE(slurp(good).find("<svg"), std::string::npos);
  int files = 0;
  for (const auto& e : fs::directory_iterator(dir)) files += e.is_regular_file();
  EXPECT_EQ(files, 2);
}

// F13: a directory as an input: "no header row", "missing VER section" or an internal error (--config).
TEST(DesignerCli, DirectoryAsInputIsNamedAsSuch) {
  const fs::path d = work_dir() / "f13_adir.cbf";
  fs::create_directories(d);
  const std::string out = (work_dir() / "f13.json").string();
  const std::string msg = d.string() + ":0: is a directory, not a file";
  expect_bad_input(design_args(out, d.string()), msg, "");
  expect_bad_input(design_args(out, kCase + "plant.csv", d.string()), msg, "");
  expect_bad_input("solve-cbf " + d.string(), msg, "");
  EXPECT_FALSE(fs::exists(out));
}

// F1, F3, F4, F8: design.yaml values that hung (ccp_max_iterations 1e9, ccp_tol 1e-300), overflowed to an
// internal error (gm_db 6000), a key that is a list (internal error), a second document (ignored).
TEST(DesignerCli, ConfigOutOfRangeOrMalformedExitsTwoNamingTheLine) {
  const std::string out = (work_dir() / "f3.json").string();
  const auto config = [&](const std::string& name, const std::string& text) {
    return design_args(out, kCase + "plant.csv", yaml_file(name, text));
  };
  const std::string p = (work_dir() / "").string();
  expect_bad_input(config("f3.yaml", "pm_deg: 20.0\ngm_db: 6000\n"), p + "f3.yaml:2: key 'gm_db': ", "(0, 40]");
  expect_bad_input(config("f1.yaml", "ccp_max_iterations: 1000000000\nccp_tol: 1e-300\n"),
                   p + "f1.yaml:", "ccp_");
  expect_bad_input(config("f1b.yaml", "ccp_tol: 1e-300\n"), p + "f1b.yaml:1: key 'ccp_tol': ", "1e-14");
  expect_bad_input(config("f4.yaml", "? [gm_db]\n: 4\n"), p + "f4.yaml:1: ", "a key must be a plain name");
  expect_bad_input(config("f8.yaml", "gm_db: 4.0\n---\ngm_db: 5.0\nbogus_key: 1\n"), p + "f8.yaml:3: ",
                   "a second YAML document");
  EXPECT_FALSE(fs::exists(out));
}

// F5, F12: data that the design cannot use gave a wrong omega with exit 0 (a region of 2 samples) or a
// message naming no file (P_mm zero, a zero disturbance column, no FRF point in peak_band_hz).
TEST(DesignerCli, DataTheDesignCannotUseNamesTheFile) {
  const std::string out = (work_dir() / "f12.json").string();
  const fs::path plant = work_dir() / "f12_plant.csv";
  const int zero_line = copy_csv_zeroing(kCase + "plant.csv", plant, {"P_y_y_re", "P_y_y_im"}, [](int r) { return r == 2; });
  expect_bad_input(design_args(out, plant.string()), plant.string() + ":" + std::to_string(zero_line) + ": P_y_y is zero at ",
                   "interaction matrix");
  const fs::path dist = work_dir() / "f12_disturbance.csv";
  copy_csv_zeroing(kCase + "disturbance.csv", dist, {"x"}, [](int) { return true; });
  std::string args = design_args(out);
  args.replace(args.find(kCase + "disturbance.csv"), (kCase + "disturbance.csv").size(), dist.string());
  expect_bad_input(args, dist.string() + ":", "column 'x' (the designed axis) is zero at every frequency point");
  const std::string band = yaml_file("f12_band.yaml", "gm_db: 4\npeak_band_hz: [600, 700]\n");
  expect_bad_input(design_args(out, kCase + "plant.csv", band), band + ":2: key 'peak_band_hz': ", "holds no FRF point");

  // errors.csv written here: region 1 of 64 samples, region 2 of 2 (an all-zero Hann window).
  const fs::path errors = work_dir() / "f5_errors.csv";
  {
    std::ofstream o(errors);
    o << "t_s,region,x,y,tz,z,tx,ty\n";
    for (int i = 0; i < 64; ++i) o << i * 0.001 << ",1," << std::sin(0.3 * i) << ",0,0,0,0,0\n";
    o << "1,2,1,1,1,1,1,1\n1.001,2,2,2,2,2,2,2\n";
  }
  const std::string no_dist = "design --plant " + kCase + "plant.csv --controller " + kCase + "controller.csv --errors " +
                              errors.string() + " --axis x --out " + out;
  expect_bad_input(no_dist, errors.string() + ":66: region 2 has 2 samples, fewer than 8", "Hann");
  expect_bad_input(no_dist + " --disturbance " + kCase + "disturbance.csv", errors.string() + ":66: ", "fewer than 8");
  {
    std::ofstream o(errors);
    o << "t_s,region,x,y,tz,z,tx,ty\n";
    for (int i = 0; i < 64; ++i) o << i * 0.001 << ",1,7," << std::sin(0.3 * i) << ",0,0,0,0\n";
  }
  expect_bad_input(no_dist, errors.string() + ":1: column 'x' (the designed axis) is constant", "");
  EXPECT_FALSE(fs::exists(out));
}

// F11 (CBF side): a NUL byte inside a value ("1\0junk" read as 1, exit 0).
TEST(DesignerCli, SolveCbfRejectsANulByteAtItsLine) {
  const fs::path p = work_dir() / "f11_nul.cbf";
  const char cbf[] = "VER\n3\nOBJSENSE\nMIN\nVAR\n1 1\nL+ 1\nOBJACOORD\n1\n0 1\0junk\n";
  std::ofstream(p, std::ios::binary) << std::string(cbf, sizeof cbf - 1);
  expect_bad_input("solve-cbf " + p.string(), p.string() + ":10: NUL byte", "");
}
