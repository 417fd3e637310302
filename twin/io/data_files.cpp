#include "twin/io/data_files.h"

#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <limits>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <set>
#include <sstream>

#include "twin/io/csv.h"
#include "twin/io/input_file.h"

namespace scantwin::io {

using detail::CsvReader;
using detail::format_metadata;
using detail::format_number;

DataError::DataError(const std::string& file, std::size_t line, const std::string& problem)
    : std::runtime_error(file + ":" + std::to_string(line) + ": " + problem),
      file_(file),
      line_(line),
      problem_(problem) {}

void require_not_directory(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw DataError(path, 0, "is a directory, not a file");
}

void require_text_file(const std::string& path) { require_text(read_input_file(path, kMaxCbfBytes), path); }

void require_text(const std::string& text, const std::string& name) {
  const auto nul = text.find('\0');
  if (nul == std::string::npos) return;
  const std::size_t line = 1 + static_cast<std::size_t>(std::count(text.begin(), text.begin() + nul, '\n'));
  throw DataError(name, line, detail::kNulInLine);
}

namespace {

// Reads a CSV input once (io::read_input_file: no device, no FIFO without writer, bounded size) and
// parses it from memory.
template <class Parse>
auto read_csv_file(const std::string& path, Parse parse) {
  const std::string text = read_input_file(path, kMaxCsvBytes);
  MemoryStream in(text);
  return parse(in);
}

// Strictly increasing, positive frequency; optional check against a reference grid.
class FrequencyColumn {
 public:
  FrequencyColumn(const CsvReader& r, const GridCheck& grid) : r_(r), grid_(grid), col_(r.require("freq_hz")) {}
  double read(std::size_t row) {
    const double f = r_.number(col_);
    if (!(f > 0.0)) r_.fail("freq_hz must be > 0, got " + format_number(f));
    if (row > 0 && !(f > last_))
      r_.fail("freq_hz not strictly increasing (" + format_number(f) + " after " + format_number(last_) + ")");
    if (grid_.freq_hz) {
      const auto& g = *grid_.freq_hz;
      if (row >= g.size())
        r_.fail("more frequency points than " + grid_.source + " (" + std::to_string(g.size()) + ")");
      if (std::abs(f - g[row]) > kGridRelativeTolerance * std::abs(g[row]))
        r_.fail("freq_hz " + format_number(f) + " differs from " + grid_.source + " point " +
                std::to_string(row + 1) + " (" + format_number(g[row]) + ") by more than 1e-9 relative");
    }
    last_ = f;
    return f;
  }
  void finish(std::size_t rows) const {
    if (rows == 0) r_.fail("no data rows");
    if (grid_.freq_hz && rows != grid_.freq_hz->size())
      r_.fail("has " + std::to_string(rows) + " frequency points, " + grid_.source + " has " +
              std::to_string(grid_.freq_hz->size()));
  }

 private:
  const CsvReader& r_;
  GridCheck grid_;
  std::size_t col_;
  double last_ = 0.0;
};

std::string axis_list() { return "x y tz z tx ty"; }

std::string units_note() {
  return "outputs in count (x y z: 1 count = 1 nm; tz tx ty: 1 count = 1 nrad); inputs in N (x y z) or N m "
         "(tz tx ty)";
}

void check_grid_sizes(std::size_t nf, std::size_t nd, const char* what) {
  if (nf == 0) throw std::invalid_argument(std::string(what) + ": no frequency points");
  if (nf != nd)
    throw std::invalid_argument(std::string(what) + ": " + std::to_string(nf) + " frequencies but " +
                                std::to_string(nd) + " data points");
}

void check_writable_grid(const std::vector<double>& f, const char* what) {
  for (std::size_t k = 0; k < f.size(); ++k) {
    if (!std::isfinite(f[k]) || !(f[k] > 0.0))
      throw std::invalid_argument(std::string(what) + ": frequency " + std::to_string(k) + " not finite and > 0");
    if (k > 0 && !(f[k] > f[k - 1]))
      throw std::invalid_argument(std::string(what) + ": frequencies not strictly increasing at index " +
                                  std::to_string(k));
  }
}

void check_finite(double v, const char* what, std::size_t k) {
  if (!std::isfinite(v))
    throw std::invalid_argument(std::string(what) + ": non-finite value at index " + std::to_string(k));
}

// The data rows of a grid CSV: each row's frequency into freq_hz, then read_row() reads the rest.
template <class ReadRow>
void read_grid_rows(CsvReader& r, FrequencyColumn& freq, std::vector<double>& freq_hz, ReadRow read_row) {
  while (r.next()) {
    freq_hz.push_back(freq.read(freq_hz.size()));
    read_row();
  }
  freq.finish(freq_hz.size());
}

}  // namespace

// ---------------------------------------------------------------- plant.csv
PlantFrf parse_plant_csv(std::istream& in, const std::string& name, Metadata* metadata) {
  CsvReader r(in, name, metadata);
  FrequencyColumn freq(r, GridCheck{});
  std::array<std::array<std::size_t, 2>, kNumAxes * kNumAxes> cols{};
  for (int o = 0; o < kNumAxes; ++o)
    for (int i = 0; i < kNumAxes; ++i) {
      const std::string base = "P_" + axis_name(o) + "_" + axis_name(i) + "_";
      cols[o * kNumAxes + i] = {r.require(base + "re"), r.require(base + "im")};
    }
  PlantFrf plant;
  read_grid_rows(r, freq, plant.freq_hz, [&] {
    Mat6c P;
    for (int o = 0; o < kNumAxes; ++o)
      for (int i = 0; i < kNumAxes; ++i) {
        const auto& c = cols[o * kNumAxes + i];
        P(o, i) = cdouble(r.number(c[0]), r.number(c[1]));
      }
    plant.P.push_back(P);
  });
  return plant;
}

PlantFrf read_plant_csv(const std::string& path, Metadata* metadata) {
  return read_csv_file(path, [&](std::istream& in) { return parse_plant_csv(in, path, metadata); });
}

// ---------------------------------------------------------------- controller.csv
ControllerFrf parse_controller_csv(std::istream& in, const std::string& name, const GridCheck& grid,
                                   Metadata* metadata) {
  CsvReader r(in, name, metadata);
  FrequencyColumn freq(r, grid);
  std::array<std::array<std::size_t, 2>, kNumAxes> cols{};
  for (int a = 0; a < kNumAxes; ++a)
    cols[a] = {r.require("C_" + axis_name(a) + "_re"), r.require("C_" + axis_name(a) + "_im")};
  ControllerFrf ctrl;
  read_grid_rows(r, freq, ctrl.freq_hz, [&] {
    Vec6c C;
    for (int a = 0; a < kNumAxes; ++a) C(a) = cdouble(r.number(cols[a][0]), r.number(cols[a][1]));
    ctrl.C.push_back(C);
  });
  return ctrl;
}

ControllerFrf read_controller_csv(const std::string& path, const GridCheck& grid, Metadata* metadata) {
  return read_csv_file(path, [&](std::istream& in) { return parse_controller_csv(in, path, grid, metadata); });
}

// ---------------------------------------------------------------- disturbance.csv
DisturbanceSpectrum parse_disturbance_csv(std::istream& in, const std::string& name, const GridCheck& grid,
                                          Metadata* metadata) {
  CsvReader r(in, name, metadata);
  FrequencyColumn freq(r, grid);
  std::array<std::size_t, kNumAxes> cols{};
  for (int a = 0; a < kNumAxes; ++a) cols[a] = r.require(axis_name(a));
  DisturbanceSpectrum d;
  read_grid_rows(r, freq, d.freq_hz, [&] {
    Vec6 v;
    for (int a = 0; a < kNumAxes; ++a) {
      v(a) = r.number(cols[a]);
      if (v(a) < 0.0) r.fail("amplitude in column '" + axis_name(a) + "' is negative (" + format_number(v(a)) + ")");
    }
    d.amplitude.push_back(v);
  });
  return d;
}

DisturbanceSpectrum read_disturbance_csv(const std::string& path, const GridCheck& grid, Metadata* metadata) {
  return read_csv_file(path, [&](std::istream& in) { return parse_disturbance_csv(in, path, grid, metadata); });
}

// ---------------------------------------------------------------- errors.csv
ScanRecord parse_errors_csv(std::istream& in, const std::string& name, Metadata* metadata) {
  CsvReader r(in, name, metadata);
  const std::size_t ct = r.require("t_s"), cr = r.require("region");
  std::array<std::size_t, kNumAxes> cols{};
  for (int a = 0; a < kNumAxes; ++a) cols[a] = r.require(axis_name(a));

  struct Building {
    int region;
    std::size_t first_line;
    std::vector<double> t;
    std::vector<std::size_t> lines;
    std::vector<std::array<double, kNumAxes>> e;
    int max_decimals = 0;  // -1 once any stamp used exponent notation
  };
  std::vector<Building> regions;
  std::map<int, std::size_t> first_line_of;  // region id -> line where it began
  while (r.next()) {
    const long region = r.integer(cr);
    if (region < 1 || region > kMaxRegionId)
      r.fail("region " + std::to_string(region) + " out of range (regions are numbered 1..R, R <= " +
             std::to_string(kMaxRegionId) + ")");
    const double t = r.number(ct);
    if (regions.empty() || regions.back().region != region) {
      auto it = first_line_of.find(static_cast<int>(region));
      if (it != first_line_of.end())
        r.fail("rows of region " + std::to_string(region) + " are not contiguous (region began at line " +
               std::to_string(it->second) + ")");
      first_line_of[static_cast<int>(region)] = r.line();
      regions.push_back(Building{static_cast<int>(region), r.line(), {}, {}, {}, 0});
    }
    Building& b = regions.back();
    if (!b.t.empty() && !(t > b.t.back()))
      r.fail("t_s not strictly increasing within region " + std::to_string(region) + " (" + format_number(t) +
             " after " + format_number(b.t.back()) + ")");
    const int dec = r.decimals(ct);
    if (dec < 0 || b.max_decimals < 0)
      b.max_decimals = -1;
    else
      b.max_decimals = std::max(b.max_decimals, dec);
    b.t.push_back(t);
    b.lines.push_back(r.line());
    std::array<double, kNumAxes> e{};
    for (int a = 0; a < kNumAxes; ++a) e[a] = r.number(cols[a]);
    b.e.push_back(e);
  }
  if (regions.empty()) r.fail("no data rows");
  const int R = static_cast<int>(regions.size());
  for (const auto& b : regions)
    if (b.region > R)
      r.fail_at(b.first_line, "region " + std::to_string(b.region) + " out of range: the file has " +
                                  std::to_string(R) + " regions, numbered 1.." + std::to_string(R));

  ScanRecord record;
  for (auto& b : regions) {
    const std::size_t n = b.t.size();
    if (n < 2)
      r.fail_at(b.first_line, "region " + std::to_string(b.region) + " has fewer than 2 samples");  // no period
    const double T = (b.t.back() - b.t.front()) / static_cast<double>(n - 1);
    if (!(T >= kMinSamplePeriodS))
      r.fail_at(b.lines[1], "t_s: sample period " + format_number(T) + " s of region " + std::to_string(b.region) +
                                " is below 1e-9 s");
    // Printed stamps with d decimals carry a rounding of 0.5e-d each, so a step may deviate by 1e-d.
    const double rounding = b.max_decimals >= 0 ? std::pow(10.0, -b.max_decimals) : 0.0;
    const double tol = kSamplePeriodRelativeTolerance * T + 1.01 * rounding +
                       4.0 * std::numeric_limits<double>::epsilon() * std::abs(b.t.back());
    for (std::size_t k = 1; k < n; ++k) {
      const double dt = b.t[k] - b.t[k - 1];
      if (std::abs(dt - T) > tol)
        r.fail_at(b.lines[k], "non-uniform sample period in region " + std::to_string(b.region) + ": step " +
                                  format_number(dt) + " s, region mean " + format_number(T) + " s");
    }
    if (n < kMinRegionSamples)
      r.fail_at(b.first_line, "region " + std::to_string(b.region) + " has " + std::to_string(n) +
                                  " samples, fewer than " + std::to_string(kMinRegionSamples) +
                                  " (its Hann-windowed spectrum would be all zero or meaningless)");
    RegionRecord rr;
    rr.region = b.region;
    rr.sample_period_s = T;
    rr.t_s = std::move(b.t);
    rr.error.resize(kNumAxes, static_cast<Eigen::Index>(n));
    for (std::size_t k = 0; k < n; ++k)
      for (int a = 0; a < kNumAxes; ++a) rr.error(a, static_cast<Eigen::Index>(k)) = b.e[k][a];
    record.regions.push_back(std::move(rr));
  }
  return record;
}

ScanRecord read_errors_csv(const std::string& path, Metadata* metadata) {
  return read_csv_file(path, [&](std::istream& in) { return parse_errors_csv(in, path, metadata); });
}

// ---------------------------------------------------------------- writers
void write_file_atomically(const std::string& path, const std::string& content) {
  StagedFiles f;
  f.stage(path, content);
  f.commit();
}

StagedFiles::~StagedFiles() {
  for (const auto& [tmp, path] : staged_) std::remove(tmp.c_str());
}

void StagedFiles::stage(const std::string& path, const std::string& content) {
  std::random_device rd;
  const std::string tmp = path + ".tmp" + std::to_string(rd() % 1000000u);
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error(path + ": cannot open for writing: " + std::strerror(errno));
    staged_.emplace_back(tmp, path);  // removed by the destructor unless committed
    errno = 0;
    out << content;
    out.flush();
    if (!out) throw std::runtime_error(path + ": write failed" + (errno ? std::string(": ") + std::strerror(errno) : ""));
  }
}

void StagedFiles::commit() {
  while (!staged_.empty()) {
    const auto& [tmp, path] = staged_.front();
    if (std::rename(tmp.c_str(), path.c_str()) != 0)
      throw std::runtime_error(path + ": cannot rename temporary file into place");
    staged_.erase(staged_.begin());
  }
}

namespace {
Metadata with_builtin(Metadata builtin, const Metadata& extra) {
  builtin.insert(builtin.end(), extra.begin(), extra.end());
  return builtin;
}

// What a grid CSV says about itself in its metadata (besides the axes).
struct GridCsvInfo {
  const char* file;  // "plant.csv", ...
  std::string content, units;
};

// A CSV on an FRF grid: metadata, the header "freq_hz,<columns>", one row per frequency point;
// values(k, row) appends point k's values, each checked finite (`writer` and k name a bad one).
template <class Values>
void write_grid_csv(const std::string& path, const char* writer, const std::vector<double>& freq_hz,
                    std::size_t data_points, const GridCsvInfo& info, const std::vector<std::string>& columns,
                    const Metadata& extra, Values values) {
  check_grid_sizes(freq_hz.size(), data_points, writer);
  check_writable_grid(freq_hz, writer);
  std::string s = format_metadata(with_builtin(
      {{"format", std::string("scantwin ") + info.file + " " + data_format_version()},
       {"content", info.content},
       {"units", info.units},
       {"axes", axis_list()}},
      extra));
  s += "freq_hz";
  for (const auto& c : columns) s += "," + c;
  s += "\n";
  std::vector<double> row;
  for (std::size_t k = 0; k < freq_hz.size(); ++k) {
    s += format_number(freq_hz[k]);
    row.clear();
    values(k, row);
    for (double v : row) {
      check_finite(v, writer, k);
      s += "," + format_number(v);
    }
    s += "\n";
  }
  write_file_atomically(path, s);
}

// "<prefix>_re", "<prefix>_im" for each prefix.
std::vector<std::string> complex_columns(const std::vector<std::string>& prefixes) {
  std::vector<std::string> c;
  for (const auto& p : prefixes) {
    c.push_back(p + "_re");
    c.push_back(p + "_im");
  }
  return c;
}
}  // namespace

void write_plant_csv(const std::string& path, const PlantFrf& plant, const Metadata& extra) {
  std::vector<std::string> entries;
  for (int o = 0; o < kNumAxes; ++o)
    for (int i = 0; i < kNumAxes; ++i) entries.push_back("P_" + axis_name(o) + "_" + axis_name(i));
  write_grid_csv(path, "write_plant_csv", plant.freq_hz, plant.P.size(),
                 {"plant.csv", "plant FRF P (outputs x inputs), count per N or N m", "freq_hz in Hz; " + units_note()},
                 complex_columns(entries), extra, [&](std::size_t k, std::vector<double>& row) {
                   for (int o = 0; o < kNumAxes; ++o)
                     for (int i = 0; i < kNumAxes; ++i) {
                       row.push_back(plant.P[k](o, i).real());
                       row.push_back(plant.P[k](o, i).imag());
                     }
                 });
}

void write_controller_csv(const std::string& path, const ControllerFrf& ctrl, const Metadata& extra) {
  std::vector<std::string> entries;
  for (int a = 0; a < kNumAxes; ++a) entries.push_back("C_" + axis_name(a));
  write_grid_csv(path, "write_controller_csv", ctrl.freq_hz, ctrl.C.size(),
                 {"controller.csv", "fixed diagonal feedback controller FRF C_a",
                  "freq_hz in Hz; C_x C_y C_z in N/count, C_tz C_tx C_ty in N m/count"},
                 complex_columns(entries), extra, [&](std::size_t k, std::vector<double>& row) {
                   for (int a = 0; a < kNumAxes; ++a) {
                     row.push_back(ctrl.C[k](a).real());
                     row.push_back(ctrl.C[k](a).imag());
                   }
                 });
}

void write_disturbance_csv(const std::string& path, const DisturbanceSpectrum& d, const Metadata& extra) {
  std::vector<std::string> columns;
  for (int a = 0; a < kNumAxes; ++a) columns.push_back(axis_name(a));
  write_grid_csv(path, "write_disturbance_csv", d.freq_hz, d.amplitude.size(),
                 {"disturbance.csv", "output disturbance amplitude spectrum |d_l| on the FRF points",
                  "freq_hz in Hz; amplitudes in count (x y z: nm; tz tx ty: nrad)"},
                 columns, extra, [&](std::size_t k, std::vector<double>& row) {
                   for (int a = 0; a < kNumAxes; ++a) {
                     const double v = d.amplitude[k](a);
                     check_finite(v, "write_disturbance_csv", k);
                     if (v < 0.0)
                       throw std::invalid_argument("write_disturbance_csv: negative amplitude at index " +
                                                   std::to_string(k));
                     row.push_back(v);
                   }
                 });
}

void write_errors_csv(const std::string& path, const ScanRecord& record, const Metadata& extra) {
  if (record.regions.empty()) throw std::invalid_argument("write_errors_csv: no regions");
  const int R = static_cast<int>(record.regions.size());
  std::set<int> ids;
  for (const auto& rr : record.regions) {
    if (rr.region < 1 || rr.region > R || !ids.insert(rr.region).second)
      throw std::invalid_argument("write_errors_csv: region ids must be 1.." + std::to_string(R) +
                                  ", each once (got " + std::to_string(rr.region) + ")");
    if (rr.error.cols() != static_cast<Eigen::Index>(rr.t_s.size()) || rr.t_s.size() < 2)
      throw std::invalid_argument("write_errors_csv: region " + std::to_string(rr.region) +
                                  ": need >= 2 samples and one error column per time stamp");
  }
  std::string s = format_metadata(with_builtin(
      {{"format", std::string("scantwin errors.csv ") + data_format_version()},
       {"content", "scan tracking error per region, without the filter being designed"},
       {"units", "t_s in s; errors in count (x y z: 1 count = 1 nm; tz tx ty: 1 count = 1 nrad)"},
       {"regions", std::to_string(R)}},
      extra));
  s += "t_s,region";
  for (int a = 0; a < kNumAxes; ++a) s += "," + axis_name(a);
  s += "\n";
  for (const auto& rr : record.regions) {
    const std::string reg = std::to_string(rr.region);
    for (std::size_t k = 0; k < rr.t_s.size(); ++k) {
      check_finite(rr.t_s[k], "write_errors_csv", k);
      if (k > 0 && !(rr.t_s[k] > rr.t_s[k - 1]))
        throw std::invalid_argument("write_errors_csv: t_s not strictly increasing in region " + reg);
      s += format_number(rr.t_s[k]) + "," + reg;
      for (int a = 0; a < kNumAxes; ++a) {
        const double v = rr.error(a, static_cast<Eigen::Index>(k));
        check_finite(v, "write_errors_csv", k);
        s += "," + format_number(v);
      }
      s += "\n";
    }
  }
  write_file_atomically(path, s);
}

// ---------------------------------------------------------------- filter.json
nlohmann::json to_json(const FilterResultFile& r) {
  nlohmann::json j = nlohmann::json::object();
  j["axis"] = r.axis;
  j["omega_rad_s"] = r.filter.omega_rad_s;
  j["rho"] = r.filter.rho;
  j["eta"] = r.filter.eta;
  j["alpha"] = r.alpha;
  j["feasible"] = r.feasible;
  if (!r.predicted_rms.empty()) {
    nlohmann::json p = nlohmann::json::object();
    for (int a = 0; a < kNumAxes; ++a) {  // axis order of data-formats.md
      auto it = r.predicted_rms.find(axis_name(a));
      if (it != r.predicted_rms.end()) p[it->first] = {{"without", it->second.without}, {"with", it->second.with}};
    }
    j["predicted_rms"] = p;
  }
  if (!r.extra.is_null()) {
    if (!r.extra.is_object()) throw std::invalid_argument("FilterResultFile::extra must be a JSON object");
    for (auto it = r.extra.begin(); it != r.extra.end(); ++it) {
      if (j.contains(it.key())) throw std::invalid_argument("FilterResultFile::extra repeats key '" + it.key() + "'");
      j[it.key()] = it.value();
    }
  }
  return j;
}

namespace {
// Line (1-based) of the `occurrence`-th "key" in a JSON text, 0 when absent: filter.json is small and
// flat, so the quoted key names the line of the value it is checked for.
std::size_t json_key_line(const std::string& text, const std::string& key, int occurrence = 1) {
  const std::string quoted = "\"" + key + "\"";
  std::size_t pos = 0;
  for (int k = 0; k < occurrence; ++k, ++pos)
    if ((pos = text.find(quoted, pos)) == std::string::npos) return 0;
  --pos;
  return 1 + static_cast<std::size_t>(std::count(text.begin(), text.begin() + static_cast<long>(pos), '\n'));
}
std::size_t line_at_byte(const std::string& text, std::size_t byte) {
  byte = std::min(byte, text.size());
  return 1 + static_cast<std::size_t>(std::count(text.begin(), text.begin() + static_cast<long>(byte), '\n'));
}
}  // namespace

FilterResultFile filter_result_from_json(const nlohmann::json& j, const std::string& name) {
  return filter_result_from_json(j, name, std::string());
}

FilterResultFile filter_result_from_json(const nlohmann::json& j, const std::string& name, const std::string& text) {
  auto line = [&](const std::string& key) { return text.empty() ? 0 : json_key_line(text, key); };
  auto fail = [&](const std::string& key, const std::string& problem) -> DataError {
    return DataError(name, key.empty() ? 0 : line(key), problem);
  };
  if (!j.is_object()) throw DataError(name, 0, "top level is not a JSON object");
  FilterResultFile r;
  auto num = [&](const char* key) {
    if (!j.contains(key)) throw fail("", std::string("missing key '") + key + "'");
    if (!j[key].is_number()) throw fail(key, std::string("key '") + key + "' is not a number");
    const double v = j[key].get<double>();
    if (!std::isfinite(v)) throw fail(key, std::string("key '") + key + "' is not finite");
    return v;
  };
  if (!j.contains("axis") || !j["axis"].is_string()) throw fail("axis", "missing or non-string key 'axis'");
  r.axis = j["axis"].get<std::string>();
  if (!axis_index(r.axis)) throw fail("axis", "unknown axis '" + r.axis + "'");
  r.filter.omega_rad_s = num("omega_rad_s");
  r.filter.rho = num("rho");
  r.filter.eta = num("eta");
  r.alpha = num("alpha");
  // The peak filter of eq. 1 has omega > 0 and damping ratios in [0, 1] (twin/peak_filter.h); a file
  // outside them is not a filter this program designed, and its curves would not mean anything.
  if (!j.contains("feasible") || !j["feasible"].is_boolean()) throw fail("feasible", "missing or non-boolean key 'feasible'");
  r.feasible = j["feasible"].get<bool>();
  // A result without a filter (feasible false: infeasible, or the run's "no filter was applied"
  // record) may say omega 0; a feasible one is a filter and needs omega > 0.
  if (r.feasible ? !(r.filter.omega_rad_s > 0.0) : !(r.filter.omega_rad_s >= 0.0))
    throw fail("omega_rad_s", r.feasible ? "key 'omega_rad_s' must be > 0 rad/s" : "key 'omega_rad_s' must be >= 0 rad/s");
  if (!(r.filter.rho >= 0.0 && r.filter.rho <= 1.0)) throw fail("rho", "key 'rho' must be in [0, 1] (eq. 1)");
  if (!(r.filter.eta >= 0.0 && r.filter.eta <= 1.0)) throw fail("eta", "key 'eta' must be in [0, 1] (eq. 1)");
  if (!(r.alpha >= 0.0)) throw fail("alpha", "key 'alpha' must be >= 0");
  if (j.contains("predicted_rms")) {
    const auto& p = j["predicted_rms"];
    if (!p.is_object()) throw fail("predicted_rms", "'predicted_rms' is not an object");
    for (auto it = p.begin(); it != p.end(); ++it) {
      if (!axis_index(it.key())) throw fail("predicted_rms", "predicted_rms: unknown axis '" + it.key() + "'");
      const auto& v = it.value();
      if (!v.is_object() || !v.contains("without") || !v.contains("with") || !v["without"].is_number() ||
          !v["with"].is_number())
        throw fail("predicted_rms", "predicted_rms." + it.key() + " needs numbers 'without' and 'with'");
      const double without = v["without"].get<double>(), with = v["with"].get<double>();
      if (!(std::isfinite(without) && without >= 0.0 && std::isfinite(with) && with >= 0.0))
        throw fail("predicted_rms", "predicted_rms." + it.key() + ": 'without' and 'with' must be finite and >= 0");
      r.predicted_rms[it.key()] = {without, with};
    }
  }
  for (auto it = j.begin(); it != j.end(); ++it) {
    static const std::set<std::string> known = {"axis", "omega_rad_s", "rho", "eta", "alpha", "feasible", "predicted_rms"};
    if (!known.count(it.key())) r.extra[it.key()] = it.value();
  }
  return r;
}

nlohmann::json parse_json_text(const std::string& text, const std::string& name) {
  require_text(text, name);
  // Duplicate keys: nlohmann keeps the last one silently; refused here, per object (a stack of key sets).
  std::vector<std::set<std::string>> open;
  std::map<std::string, int> seen_count;  // occurrences of a quoted key so far, for its line
  std::string duplicate;
  int duplicate_occurrence = 0;
  auto callback = [&](int, nlohmann::json::parse_event_t ev, nlohmann::json& parsed) {
    using E = nlohmann::json::parse_event_t;
    if (ev == E::object_start) open.emplace_back();
    if (ev == E::object_end && !open.empty()) open.pop_back();
    if (ev == E::key && parsed.is_string()) {
      const std::string k = parsed.get<std::string>();
      const int n = ++seen_count[k];
      if (!open.empty() && !open.back().insert(k).second && duplicate.empty()) {
        duplicate = k;
        duplicate_occurrence = n;
      }
    }
    return true;
  };
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text, callback);  // the whole text: trailing garbage is a parse error
  } catch (const nlohmann::json::parse_error& e) {
    throw DataError(name, line_at_byte(text, e.byte == 0 ? 0 : e.byte - 1), std::string("invalid JSON: ") + e.what());
  } catch (const nlohmann::json::exception& e) {  // e.g. out_of_range 406: a number like 1e400 overflows a double
    std::string what = e.what();
    std::size_t line = 0;
    const auto q = what.find('\'');
    if (q != std::string::npos) {
      const auto q2 = what.find('\'', q + 1);
      const auto at = q2 == std::string::npos ? std::string::npos : text.find(what.substr(q + 1, q2 - q - 1));
      if (at != std::string::npos) line = line_at_byte(text, at);
    }
    throw DataError(name, line, std::string("invalid JSON: ") + what);
  }
  if (!duplicate.empty())
    throw DataError(name, json_key_line(text, duplicate, duplicate_occurrence),
                    "duplicate key '" + duplicate + "' (JSON readers disagree on which one counts)");
  return j;
}

void write_filter_json(const std::string& path, const FilterResultFile& result) {
  write_file_atomically(path, to_json(result).dump(2) + "\n");
}

FilterResultFile read_filter_json(const std::string& path) {
  const std::string text = read_input_file(path, kMaxSettingsBytes);
  return filter_result_from_json(parse_json_text(text, path), path, text);
}

}  // namespace scantwin::io
