// io::read_input_file and the strict JSON / number checks added for issue 19's hostile inputs.
#include <gtest/gtest.h>

#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <thread>

#include "twin/io/data_files.h"
#include "twin/io/input_file.h"
#include "twin/io/output_paths.h"

namespace io = scantwin::io;
namespace fs = std::filesystem;

namespace {

fs::path temp_dir() {
  const fs::path d = fs::temp_directory_path() / ("scantwin_input_file_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const io::DataError& e) {
    return e.what();
  }
  return "(no error)";
}

}  // namespace

TEST(InputFile, RegularFileReadWhole) {
  const fs::path p = temp_dir() / "a.txt";
  std::ofstream(p) << "line 1\nline 2\n";
  EXPECT_EQ(io::read_input_file(p.string(), 100), "line 1\nline 2\n");
  EXPECT_EQ(error_of([&] { io::read_input_file(p.string(), 5); }),
            p.string() + ":0: is larger than 5 bytes, the most this input may have");
}

TEST(InputFile, DeviceAndDirectoryRefusedWithoutReading) {
  EXPECT_EQ(error_of([] { io::read_input_file("/dev/zero", 1 << 20); }),
            "/dev/zero:0: is a character device, not a regular file");
  const fs::path d = temp_dir();
  EXPECT_EQ(error_of([&] { io::read_input_file(d.string(), 10); }), d.string() + ":0: is a directory, not a file");
}

TEST(InputFile, SparseFileRefusedByItsDeclaredSize) {
  const fs::path p = temp_dir() / "sparse.csv";
  { std::ofstream(p) << ""; }
  fs::resize_file(p, std::uintmax_t{1} << 34);  // 16 GiB, no block allocated
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_NE(error_of([&] { io::read_plant_csv(p.string()); }).find(":0: is larger than 1 GiB"), std::string::npos);
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(1));  // nothing was read
  fs::remove(p);
}

TEST(InputFile, FifoWithoutWriterRefusedAfterTheWait) {
  const fs::path p = temp_dir() / "fifo";
  fs::remove(p);
  ASSERT_EQ(::mkfifo(p.c_str(), 0600), 0);
  const auto t0 = std::chrono::steady_clock::now();
  const std::string e = error_of([&] { io::read_input_file(p.string(), 100); });
  const auto waited = std::chrono::steady_clock::now() - t0;
  EXPECT_NE(e.find(":0: is a FIFO with no writer"), std::string::npos) << e;
  EXPECT_GE(waited, std::chrono::milliseconds(io::kFifoWriterWaitMs - 100));
  EXPECT_LT(waited, std::chrono::milliseconds(io::kFifoWriterWaitMs + 3000));
  fs::remove(p);
}

TEST(InputFile, FifoWithAWriterIsReadOnce) {
  const fs::path p = temp_dir() / "fifo_w";
  fs::remove(p);
  ASSERT_EQ(::mkfifo(p.c_str(), 0600), 0);
  std::thread writer([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    std::ofstream(p) << "hello\n";
  });
  EXPECT_EQ(io::read_input_file(p.string(), 100), "hello\n");
  writer.join();
  fs::remove(p);
}

TEST(StrictJson, TrailingGarbageDuplicateKeysAndOverflowNameTheLine) {
  EXPECT_EQ(error_of([] { io::parse_json_text("{\"a\": 1}\n\ngarbage\n", "f.json"); }).rfind("f.json:3: invalid JSON", 0), 0u);
  EXPECT_EQ(error_of([] { io::parse_json_text("{\n \"rho\": 1,\n \"x\": {\"rho\": 2},\n \"rho\": 3\n}", "f.json"); }),
            "f.json:4: duplicate key 'rho' (JSON readers disagree on which one counts)");
  EXPECT_EQ(error_of([] { io::parse_json_text("{\n \"rho\":\n 1e400}", "f.json"); }).rfind("f.json:3: invalid JSON", 0), 0u);
  EXPECT_EQ(error_of([] { io::parse_json_text(std::string("{\"a\":\n\"b\0\"}", 11), "f.json"); }).rfind("f.json:2: NUL", 0), 0u);
  EXPECT_NO_THROW(io::parse_json_text("{\"a\": {\"k\": 1}, \"b\": {\"k\": 2}}", "f.json"));  // same key, other objects
}

TEST(StrictJson, FilterParametersOfEq1) {
  auto with = [](const std::string& key, double v) {
    nlohmann::json j = {{"axis", "x"}, {"omega_rad_s", 40.0}, {"rho", 0.5}, {"eta", 0.05}, {"alpha", 0.1}, {"feasible", true}};
    j[key] = v;
    const std::string text = j.dump(1);
    return error_of([&] { io::filter_result_from_json(io::parse_json_text(text, "f.json"), "f.json", text); });
  };
  EXPECT_NE(with("rho", -5).find("key 'rho' must be in [0, 1]"), std::string::npos);
  EXPECT_NE(with("eta", 1e300).find("key 'eta' must be in [0, 1]"), std::string::npos);
  EXPECT_NE(with("omega_rad_s", 0).find("key 'omega_rad_s' must be > 0"), std::string::npos);
  EXPECT_NE(with("alpha", -1).find("key 'alpha' must be >= 0"), std::string::npos);
  EXPECT_EQ(with("rho", 0.9), "(no error)");
}

TEST(CsvNumbers, HugeAndSubnormalValuesRefusedAtTheirLine) {
  auto err = [](const std::string& value) {
    std::string csv = "freq_hz,x,y,tz,z,tx,ty\n1,1,1,1,1,1,1\n2," + value + ",1,1,1,1,1\n";
    std::istringstream in(csv);
    return error_of([&] { io::parse_disturbance_csv(in, "d.csv"); });
  };
  EXPECT_NE(err("1.797e308").find("d.csv:3: value '1.797e308' in column 'x' is beyond +-1e30"), std::string::npos);
  EXPECT_NE(err("4.9e-324").find("d.csv:3: value '4.9e-324' in column 'x' is subnormal"), std::string::npos);
  EXPECT_EQ(err("1e30"), "(no error)");
  EXPECT_EQ(err("2.3e-308"), "(no error)");
}

TEST(OutputPaths, VirtualFileSystemFoundBeforeWork) {
  EXPECT_NE(io::output_problem("/proc/x").find("cannot create a file in directory '/proc'"), std::string::npos)
      << io::output_problem("/proc/x");
  EXPECT_EQ(io::output_problem((temp_dir() / "ok.json").string()), "");
  EXPECT_FALSE(fs::exists(temp_dir() / (".ok.json.probe-" + std::to_string(::getpid()))));  // the probe is removed
}
