// Readers/writers of data-formats.md: round trips, the public case files, and one test per error case.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "twin/io/data_files.h"

using namespace scantwin;
namespace fs = std::filesystem;

namespace {

const std::string kCase = std::string(SCANTWIN_TEST_DATA) + "/public_paperlike/";

fs::path temp_dir() {
  static const fs::path dir = [] {  // one per process: ctest -j runs tests as concurrent processes
    fs::path p = fs::temp_directory_path() / ("scantwin_io_test_" + std::to_string(::getpid()));
    fs::create_directories(p);
    return p;
  }();
  return dir;
}

// Expects parse to throw DataError at `line` with `needle` in the message.
template <class F>
void expect_error(F&& parse, std::size_t line, const std::string& needle) {
  try {
    parse();
    FAIL() << "expected DataError containing '" << needle << "'";
  } catch (const io::DataError& e) {
    EXPECT_EQ(e.line(), line) << e.what();
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << "message must be one line";
    EXPECT_EQ(std::string(e.what()).rfind("mem.csv:" + std::to_string(line) + ": ", 0), 0u) << e.what();
  }
}

std::string controller_header() {
  std::string h = "freq_hz";
  for (int a = 0; a < kNumAxes; ++a) h += ",C_" + axis_name(a) + "_re,C_" + axis_name(a) + "_im";
  return h;
}
std::string controller_row(double f, double v = 1.0) {
  std::ostringstream s;
  s.precision(17);
  s << f;
  for (int i = 0; i < 2 * kNumAxes; ++i) s << "," << v;
  return s.str();
}

// controller_row(2.0) with its first value (the ",1" after the frequency) written as `value`.
std::string row_with_value(const std::string& value) {
  std::string row = controller_row(2.0);
  return row.replace(row.find(",1"), 2, "," + value);
}

ControllerFrf parse_ctrl(const std::string& text, const io::GridCheck& g = {}) {
  std::istringstream in(text);
  return io::parse_controller_csv(in, "mem.csv", g);
}
ScanRecord parse_err(const std::string& text) {
  std::istringstream in(text);
  return io::parse_errors_csv(in, "mem.csv");
}
std::string err_row(double t, const std::string& region, double v = 0.5) {
  std::ostringstream s;
  s.precision(17);
  s << t << "," << region;
  for (int a = 0; a < kNumAxes; ++a) s << "," << v + a;
  return s.str();
}
const std::string kErrHeader = "t_s,region,x,y,tz,z,tx,ty";

}  // namespace

TEST(DataFiles, ReadsThePublicCase) {
  io::Metadata meta;
  const PlantFrf plant = io::read_plant_csv(kCase + "plant.csv", &meta);
  ASSERT_EQ(plant.size(), 1000u);
  EXPECT_NEAR(plant.freq_hz.front(), 1.0, 1e-12);
  EXPECT_NEAR(plant.freq_hz.back(), 500.0, 1e-9);
  EXPECT_FALSE(meta.empty());
  EXPECT_EQ(meta.front().first, "generator");
  const ControllerFrf ctrl = io::read_controller_csv(kCase + "controller.csv", {&plant.freq_hz, "plant.csv"});
  EXPECT_EQ(ctrl.size(), 1000u);
  const DisturbanceSpectrum d = io::read_disturbance_csv(kCase + "disturbance.csv", {&plant.freq_hz, "plant.csv"});
  EXPECT_EQ(d.size(), 1000u);
  const ScanRecord rec = io::read_errors_csv(kCase + "errors.csv");
  ASSERT_EQ(rec.regions.size(), 4u);
  std::size_t total = 0;
  for (std::size_t r = 0; r < 4; ++r) {
    EXPECT_EQ(rec.regions[r].region, static_cast<int>(r) + 1);
    EXPECT_NEAR(rec.regions[r].sample_period_s, 0.0005, 1e-12);  // 2 kHz per the file's metadata
    total += rec.regions[r].samples();
  }
  EXPECT_EQ(total, 19614u - 14u);  // lines minus 13 comments and the header
}

TEST(DataFiles, RoundTripsExactly) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> n(0.0, 1e3);
  PlantFrf p;
  ControllerFrf c;
  DisturbanceSpectrum d;
  p.freq_hz = c.freq_hz = d.freq_hz = log_frequency_grid_hz(1.0, 500.0, 17);
  for (std::size_t k = 0; k < p.freq_hz.size(); ++k) {
    Mat6c P;
    for (int i = 0; i < 36; ++i) P(i / 6, i % 6) = cdouble(n(rng), n(rng) * 1e-9);
    p.P.push_back(P);
    Vec6c C;
    Vec6 D;
    for (int a = 0; a < 6; ++a) {
      C(a) = cdouble(n(rng), n(rng));
      D(a) = std::abs(n(rng)) / 3.0;
    }
    c.C.push_back(C);
    d.amplitude.push_back(D);
  }
  ScanRecord rec;
  for (int r = 1; r <= 3; ++r) {
    RegionRecord rr;
    rr.region = r;
    const int ns = 50 + 7 * r;
    rr.error.resize(6, ns);
    for (int i = 0; i < ns; ++i) {
      rr.t_s.push_back(10.0 * r + i / 3000.0);
      for (int a = 0; a < 6; ++a) rr.error(a, i) = n(rng);
    }
    rec.regions.push_back(rr);
  }
  const auto dir = temp_dir();
  io::write_plant_csv((dir / "p.csv").string(), p, {{"source", "unit test"}});
  io::write_controller_csv((dir / "c.csv").string(), c);
  io::write_disturbance_csv((dir / "d.csv").string(), d);
  io::write_errors_csv((dir / "e.csv").string(), rec);

  io::Metadata meta;
  const PlantFrf p2 = io::read_plant_csv((dir / "p.csv").string(), &meta);
  ASSERT_EQ(p2.size(), p.size());
  for (std::size_t k = 0; k < p.size(); ++k) {
    EXPECT_EQ(p2.freq_hz[k], p.freq_hz[k]);
    EXPECT_TRUE((p2.P[k].array() == p.P[k].array()).all());
  }
  bool has_units = false, has_source = false;
  for (const auto& [key, v] : meta) {
    has_units |= key == "units" && v.find("Hz") != std::string::npos;
    has_source |= key == "source" && v == "unit test";
  }
  EXPECT_TRUE(has_units);
  EXPECT_TRUE(has_source);
  const ControllerFrf c2 = io::read_controller_csv((dir / "c.csv").string(), {&p2.freq_hz, "p.csv"});
  for (std::size_t k = 0; k < c.size(); ++k) EXPECT_TRUE((c2.C[k].array() == c.C[k].array()).all());
  const DisturbanceSpectrum d2 = io::read_disturbance_csv((dir / "d.csv").string(), {&p2.freq_hz, "p.csv"});
  for (std::size_t k = 0; k < d.size(); ++k) EXPECT_TRUE((d2.amplitude[k].array() == d.amplitude[k].array()).all());
  const ScanRecord rec2 = io::read_errors_csv((dir / "e.csv").string());
  ASSERT_EQ(rec2.regions.size(), 3u);
  for (std::size_t r = 0; r < 3; ++r) {
    EXPECT_EQ(rec2.regions[r].t_s, rec.regions[r].t_s);
    EXPECT_TRUE((rec2.regions[r].error.array() == rec.regions[r].error.array()).all());
    EXPECT_NEAR(rec2.regions[r].sample_period_s, 1.0 / 3000.0, 1e-15);
  }
}

TEST(DataFiles, FilterJsonRoundTripAndStrictness) {
  io::FilterResultFile f;
  f.axis = "tz";
  f.filter = {41.1, 0.02325, 0.011653};
  f.alpha = 1482520.0;
  f.feasible = true;
  f.predicted_rms["x"] = {98.57, 25.49};
  f.extra["iterations"] = 12;
  const auto path = (temp_dir() / "f.json").string();
  io::write_filter_json(path, f);
  const io::FilterResultFile g = io::read_filter_json(path);
  EXPECT_EQ(g.axis, "tz");
  EXPECT_EQ(g.filter.rho, f.filter.rho);
  EXPECT_EQ(g.alpha, f.alpha);
  EXPECT_TRUE(g.feasible);
  EXPECT_EQ(g.predicted_rms.at("x").with, 25.49);
  EXPECT_EQ(g.extra.at("iterations").get<int>(), 12);
  nlohmann::json j = io::to_json(f);
  j.erase("rho");
  EXPECT_THROW(io::filter_result_from_json(j, "x.json"), io::DataError);
  j = io::to_json(f);
  j["axis"] = "q";
  EXPECT_THROW(io::filter_result_from_json(j, "x.json"), io::DataError);
}

TEST(DataFiles, WriterFailureLeavesNoFile) {
  PlantFrf p;
  p.freq_hz = {1.0, 2.0};
  p.P.assign(2, Mat6c::Identity());
  const std::string bad = (temp_dir() / "no_such_dir" / "p.csv").string();
  EXPECT_THROW(io::write_plant_csv(bad, p), std::runtime_error);
  EXPECT_FALSE(fs::exists(bad));
  p.freq_hz = {2.0, 1.0};
  EXPECT_THROW(io::write_plant_csv((temp_dir() / "p_bad.csv").string(), p), std::invalid_argument);
  EXPECT_FALSE(fs::exists(temp_dir() / "p_bad.csv"));
}

// ---------------------------------------------------------------- malformed files, one per problem
TEST(DataFilesMalformed, MissingColumn) {
  std::string h = controller_header();
  h = h.substr(0, h.rfind(','));  // drop C_ty_im
  expect_error([&] { parse_ctrl("# c: 1\n" + h + "\n"); }, 2, "missing column 'C_ty_im'");
}

TEST(DataFilesMalformed, PlantMissingColumn) {
  std::istringstream in("freq_hz,P_x_x_re\n1,2\n");
  expect_error([&] { io::parse_plant_csv(in, "mem.csv"); }, 1, "missing column 'P_x_x_im'");
}

TEST(DataFilesMalformed, NonFiniteAndNonNumeric) {
  const std::string h = controller_header() + "\n";
  expect_error([&] { parse_ctrl(h + controller_row(1.0) + "\n" + row_with_value("nan") + "\n"); }, 3, "non-finite");
  expect_error([&] { parse_ctrl(h + row_with_value("inf") + "\n"); }, 2, "non-finite");
  expect_error([&] { parse_ctrl(h + row_with_value("1.0x") + "\n"); }, 2, "not a number");
  expect_error([&] { parse_ctrl(h + row_with_value("") + "\n"); }, 2, "empty value");
}

TEST(DataFiles, NumberSyntaxOfOtherTools) {
  // Leading '+' (mantissa and exponent) and upper-case exponents, as FRF analysers write them.
  const std::string h = controller_header() + "\n";
  std::string row = "+2.5E+00";
  for (int i = 0; i < 2 * kNumAxes; ++i) row += i % 2 ? ",-1.25e-3" : ",+7.5E+01";
  const ControllerFrf c = parse_ctrl(h + row + "\n");
  ASSERT_EQ(c.freq_hz.size(), 1u);
  EXPECT_EQ(c.freq_hz[0], 2.5);
  EXPECT_EQ(c.C[0](0), cdouble(75.0, -1.25e-3));
  // Out of the range of a double, a doubled sign and a hex float are errors that name the value.
  expect_error([&] { parse_ctrl(h + row_with_value("1e999") + "\n"); }, 2, "out of the range");
  expect_error([&] { parse_ctrl(h + row_with_value("++1") + "\n"); }, 2, "'++1'");
  expect_error([&] { parse_ctrl(h + row_with_value("0x1p3") + "\n"); }, 2, "not a number");
}

TEST(DataFilesMalformed, FrequenciesNotStrictlyIncreasingOrNotPositive) {
  const std::string h = controller_header() + "\n";
  expect_error([&] { parse_ctrl(h + controller_row(1.0) + "\n" + controller_row(1.0) + "\n"); }, 3, "strictly increasing");
  expect_error([&] { parse_ctrl(h + controller_row(2.0) + "\n" + controller_row(1.5) + "\n"); }, 3, "strictly increasing");
  expect_error([&] { parse_ctrl(h + controller_row(0.0) + "\n"); }, 2, "must be > 0");
}

TEST(DataFilesMalformed, WrongRowWidthBlankLinesCommentsDuplicates) {
  const std::string h = controller_header() + "\n";
  expect_error([&] { parse_ctrl(h + controller_row(1.0) + ",7\n"); }, 2, "row has 14 fields, header has 13");
  expect_error([&] { parse_ctrl(h + controller_row(1.0) + "\n\n" + controller_row(2.0) + "\n"); }, 3, "blank line");
  expect_error([&] { parse_ctrl(h + "# late\n"); }, 2, "comment line after the header");
  expect_error([&] { parse_ctrl("freq_hz,freq_hz\n"); }, 1, "duplicate column");
  expect_error([&] { parse_ctrl("# only comments\n"); }, 1, "no header");
  expect_error([&] { parse_ctrl(h); }, 1, "no data rows");
  // Trailing blank lines, CRLF and unknown columns are fine.
  const ControllerFrf c = parse_ctrl(controller_header() + ",extra\r\n" + controller_row(1.0) + ",9\r\n\n\n");
  EXPECT_EQ(c.size(), 1u);
}

TEST(DataFilesMalformed, ControllerGridDiffersFromPlant) {
  const std::vector<double> grid = {1.0, 2.0};
  const std::string h = controller_header() + "\n";
  const io::GridCheck g{&grid, "plant.csv"};
  expect_error([&] { parse_ctrl(h + controller_row(1.0) + "\n" + controller_row(2.0 * (1 + 1e-8)) + "\n", g); }, 3,
               "differs from plant.csv point 2");
  EXPECT_NO_THROW(parse_ctrl(h + controller_row(1.0) + "\n" + controller_row(2.0 * (1 + 1e-10)) + "\n", g));
  expect_error([&] { parse_ctrl(h + controller_row(1.0) + "\n", g); }, 2, "has 1 frequency points, plant.csv has 2");
  expect_error([&] { parse_ctrl(h + controller_row(1.0) + "\n" + controller_row(2.0) + "\n" + controller_row(3.0) + "\n", g); },
               4, "more frequency points");
}

TEST(DataFilesMalformed, DisturbanceNegativeAmplitude) {
  std::istringstream in("freq_hz,x,y,tz,z,tx,ty\n1,0,0,0,-1e-3,0,0\n");
  expect_error([&] { io::parse_disturbance_csv(in, "mem.csv"); }, 2, "negative");
}

TEST(DataFilesMalformed, ErrorsRegionOutOfRangeOrNonContiguous) {
  const std::string h = kErrHeader + "\n";
  expect_error([&] { parse_err(h + err_row(0, "1") + "\n" + err_row(0.001, "1") + "\n" + err_row(1, "3") + "\n" +
                               err_row(1.001, "3") + "\n"); },
               4, "region 3 out of range: the file has 2 regions");
  expect_error([&] { parse_err(h + err_row(0, "0") + "\n"); }, 2, "out of range");
  expect_error([&] { parse_err(h + err_row(0, "1") + "\n" + err_row(0.001, "1") + "\n" + err_row(1, "2") + "\n" +
                               err_row(1.001, "2") + "\n" + err_row(2, "1") + "\n"); },
               6, "not contiguous");
  expect_error([&] { parse_err(h + err_row(0, "1.5") + "\n"); }, 2, "not an integer");
}

TEST(DataFilesMalformed, ErrorsTimeStamps) {
  const std::string h = kErrHeader + "\n";
  expect_error([&] { parse_err(h + err_row(0, "1") + "\n" + err_row(0.001, "1") + "\n" + err_row(0.001, "1") + "\n"); }, 4,
               "t_s not strictly increasing");
  expect_error([&] { parse_err(h + err_row(0, "1") + "\n" + err_row(0.001, "1") + "\n" + err_row(0.0021, "1") + "\n" +
                               err_row(0.003, "1") + "\n"); },
               4, "non-uniform sample period");
  expect_error([&] { parse_err(h + err_row(0, "1") + "\n" + err_row(1, "2") + "\n" + err_row(1.5, "2") + "\n"); }, 2,
               "fewer than 2 samples");
  // 3 kHz stamps printed with 6 decimals: steps of 0.000333/0.000334 s are rounding, not jitter.
  std::string ok = h;
  for (int i = 0; i < 30; ++i) {
    char t[32];
    std::snprintf(t, sizeof t, "%.6f", i / 3000.0);
    ok += std::string(t) + ",1,0,0,0,0,0,0\n";
  }
  const ScanRecord rec = parse_err(ok);
  EXPECT_NEAR(rec.regions[0].sample_period_s, 1.0 / 3000.0, 1e-7);
}

TEST(DataFilesMalformed, UnreadableFileNamesIt) {
  try {
    io::read_plant_csv("/nonexistent/plant.csv");
    FAIL();
  } catch (const io::DataError& e) {
    EXPECT_EQ(std::string(e.what()), "/nonexistent/plant.csv:0: cannot open file for reading: No such file or directory");
  }
}

// A region of 2 samples has an all-zero Hann window (0/0 spectra, a wrong omega without an error):
// regions need kMinRegionSamples (8), named at the region's first line.
TEST(DataFilesMalformed, ErrorsRegionTooShortForASpectrum) {
  const std::string h = kErrHeader + "\n";
  std::string text = h;
  for (int i = 0; i < 8; ++i) text += err_row(0.001 * i, "1", i) + "\n";
  EXPECT_EQ(parse_err(text).regions.size(), 1u);  // 8 samples: enough
  text += err_row(1, "2") + "\n" + err_row(1.001, "2") + "\n";
  expect_error([&] { parse_err(text); }, 10, "region 2 has 2 samples, fewer than 8");
  EXPECT_EQ(io::kMinRegionSamples, 8u);
}

// A region id beyond int (2147483648) is out of range, not wrapped to another id.
TEST(DataFilesMalformed, ErrorsRegionIdBeyondTheBoundIsOutOfRange) {
  const std::string h = kErrHeader + "\n";
  expect_error([&] { parse_err(h + err_row(0, "2147483648") + "\n" + err_row(0.1, "2147483648") + "\n"); }, 2,
               "region 2147483648 out of range");
  expect_error([&] { parse_err(h + err_row(0, "1000001") + "\n"); }, 2, "region 1000001 out of range");
}

// A NUL byte inside a value is an error naming its line (it must not end the value silently).
TEST(DataFilesMalformed, NulByteIsRejectedAtItsLine) {
  const std::string row = "0,1" + std::string(1, '\0') + "junk" + err_row(0, "1").substr(3);  // region "1\0junk"
  expect_error([&] { parse_err(kErrHeader + "\n" + row + "\n"); }, 2, "NUL byte");
  const fs::path p = temp_dir() / "nul.cbf";
  const char cbf[] = "VER\n3\nOBJACOORD\n1\n0 1\0junk\n";
  std::ofstream(p, std::ios::binary) << std::string(cbf, sizeof cbf - 1);
  try {
    io::require_text_file(p.string());
    FAIL();
  } catch (const io::DataError& e) {
    EXPECT_EQ(std::string(e.what()), p.string() + ":5: NUL byte in the line (not a text file?)");
  }
}

// A UTF-8 byte order mark (Excel's "CSV UTF-8") is skipped: it gave "missing column 'freq_hz'".
TEST(DataFiles, Utf8ByteOrderMarkIsSkipped) {
  const std::string body = controller_header() + "\r\n" + controller_row(1.0) + "\r\n" + controller_row(2.0) + "\r\n";
  const ControllerFrf c = parse_ctrl("\xEF\xBB\xBF" + body);
  ASSERT_EQ(c.freq_hz.size(), 2u);
  EXPECT_EQ(c.freq_hz[1], 2.0);
  const ControllerFrf m = parse_ctrl("\xEF\xBB\xBF# source: excel\n" + body);  // before a metadata line too
  EXPECT_EQ(m.freq_hz.size(), 2u);
  // Only at the start of the file: elsewhere it is part of a value.
  expect_error([&] { parse_ctrl(controller_header() + "\n\xEF\xBB\xBF" + controller_row(1.0) + "\n"); }, 2,
               "not a number");
}

// CR-only line ends read as one line: one clear line instead of "no header row" (data-formats.md).
TEST(DataFilesMalformed, CrOnlyLineEndsAreNamed) {
  const std::string text = controller_header() + "\r" + controller_row(1.0) + "\r" + controller_row(2.0) + "\r";
  expect_error([&] { parse_ctrl(text); }, 1, "CR-only line ends are not accepted");
  expect_error([&] { parse_ctrl("# a: 1\r# b: 2\r" + text); }, 1, "CR-only line ends");
  expect_error([&] { parse_err(kErrHeader + "\n" + err_row(0, "1") + "\r" + err_row(1e-4, "1") + "\n"); }, 2,
               "carriage return (CR) inside the line");
}

// A directory given as an input file is named as a directory (not "no header row" or a stream error).
TEST(DataFilesMalformed, DirectoryIsNamedAsSuch) {
  const fs::path d = temp_dir() / "adir.csv";
  fs::create_directories(d);
  for (auto read : {+[](const std::string& p) { io::read_plant_csv(p); },
                    +[](const std::string& p) { io::read_errors_csv(p); },
                    +[](const std::string& p) { io::read_controller_csv(p); },
                    +[](const std::string& p) { io::read_disturbance_csv(p); },
                    +[](const std::string& p) { io::read_filter_json(p); },
                    +[](const std::string& p) { io::require_text_file(p); }}) {
    try {
      read(d.string());
      FAIL();
    } catch (const io::DataError& e) {
      EXPECT_EQ(std::string(e.what()), d.string() + ":0: is a directory, not a file");
    }
  }
}

// Outputs that must appear together: nothing is left when one cannot be written.
TEST(DataFiles, StagedFilesAppearTogetherOrNotAtAll) {
  const fs::path a = temp_dir() / "staged_a.json", b = temp_dir() / "staged_b.html";
  fs::remove(a);
  fs::remove(b);
  {
    io::StagedFiles f;
    f.stage(a.string(), "a");
    EXPECT_THROW(f.stage((temp_dir() / "no_such_dir" / "b.html").string(), "b"), std::runtime_error);
  }
  EXPECT_FALSE(fs::exists(a));
  for (const auto& e : fs::directory_iterator(temp_dir()))
    EXPECT_EQ(e.path().filename().string().find("staged_a.json.tmp"), std::string::npos) << e.path();
  {
    io::StagedFiles f;
    f.stage(a.string(), "a");
    f.stage(b.string(), "b");
    EXPECT_FALSE(fs::exists(a));
    f.commit();
  }
  EXPECT_TRUE(fs::exists(a));
  EXPECT_TRUE(fs::exists(b));
}
