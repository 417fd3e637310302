#include "twin/io/mat/run_mat.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "twin/io/mat/data_vars.h"
#include "twin/io/mat/mat_file.h"

namespace scantwin::io::mat {

namespace fs = std::filesystem;

namespace {

// The monitor's tables (monitor/node: rms_scans.csv, filters.csv, events.csv, ...): `#` comment
// lines, a header, rows whose text fields are in double quotes (which may hold commas, never quotes).
struct Table {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
};

std::vector<std::string> split_row(const std::string& line, const std::string& where) {
  std::vector<std::string> f(1);
  bool quoted = false;
  for (char c : line) {
    if (c == '"') quoted = !quoted;
    else if (c == ',' && !quoted) f.emplace_back();
    else if (c != '\r') f.back() += c;
  }
  if (quoted) throw std::runtime_error(where + ": unterminated quoted field");
  return f;
}

Table read_table(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw std::runtime_error(p.string() + ":0: cannot open");
  Table t;
  std::string line;
  std::size_t n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (line.empty() || line[0] == '#') continue;
    const std::string where = p.string() + ":" + std::to_string(n);
    if (t.header.empty()) {
      t.header = split_row(line, where);
      continue;
    }
    t.rows.push_back(split_row(line, where));
    if (t.rows.back().size() != t.header.size())
      throw std::runtime_error(where + ": " + std::to_string(t.rows.back().size()) + " fields, the header has " +
                               std::to_string(t.header.size()));
  }
  if (t.header.empty()) throw std::runtime_error(p.string() + ":0: no header line");
  return t;
}

bool parse_double(const std::string& s, double& v) {
  if (s.empty()) return false;
  errno = 0;
  char* end = nullptr;
  v = std::strtod(s.c_str(), &end);
  return end == s.c_str() + s.size() && errno != ERANGE;
}

// One field per column: n x 1 double where every cell is a number (an empty cell: NaN, as in
// rms_before_after.csv where a change has no prediction), else a cellstr.
Var table_var(const std::string& name, const Table& t) {
  std::vector<Var> fields;
  for (std::size_t c = 0; c < t.header.size(); ++c) {
    std::vector<double> num;
    bool numeric = true;
    for (const auto& r : t.rows) {
      double v = 0.0;
      if (r[c].empty()) v = std::nan("");
      else if (!parse_double(r[c], v)) {
        numeric = false;
        break;
      }
      num.push_back(v);
    }
    if (numeric) fields.push_back(column(valid_name(t.header[c]), num));
    else {
      std::vector<std::string> s;
      for (const auto& r : t.rows) s.push_back(r[c]);
      fields.push_back(cellstr(valid_name(t.header[c]), s));
    }
  }
  return structure(name, std::move(fields));
}

nlohmann::json read_json(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw std::runtime_error(p.string() + ":0: cannot open");
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(p.string() + ":0: not JSON (" + std::string(e.what()) + ")");
  }
}

}  // namespace

RunMatResult write_run_mat(const std::string& report_dir, const std::string& out_path, const std::string& title) {
  RunMatResult res;
  try {
    const fs::path d(report_dir);
    Writer w(out_path);
    w.write(text("format", "scantwin run.mat v1"));
    w.write(text("title", title));
    w.write(axes_var());
    if (fs::exists(d / "plant.csv")) {
      Metadata pm;
      const PlantFrf plant = read_plant_csv((d / "plant.csv").string(), &pm);
      w.write(freq_var(plant.freq_hz));
      w.write(plant_var("P", plant));
      w.write(metadata_var("P_metadata", pm));
      if (fs::exists(d / "controller.csv"))
        w.write(controller_var("C", read_controller_csv((d / "controller.csv").string(),
                                                        GridCheck{&plant.freq_hz, (d / "plant.csv").string()})));
    }
    for (const char* which : {"errors_before", "errors_after"}) {
      const fs::path p = d / (std::string(which) + ".csv");
      if (!fs::exists(p)) continue;
      Metadata m;
      const ScanRecord r = read_errors_csv(p.string(), &m);
      w.write(errors_var(which, r, m));
    }
    if (fs::exists(d / "filter.json")) w.write(from_json("filter", read_json(d / "filter.json")));
    const std::pair<const char*, const char*> tables[] = {{"filters", "filters.csv"},   {"rms", "rms_scans.csv"},
                                                          {"rms_change", "rms_before_after.csv"},
                                                          {"events", "events.csv"}, {"rejected", "rejected.csv"}};
    for (const auto& [var, file] : tables)
      w.write(fs::exists(d / file) ? table_var(var, read_table(d / file)) : structure(var, {}));
    if (fs::exists(d / "report.json")) w.write(from_json("report", read_json(d / "report.json")));
    w.commit();
    res.written = true;
    res.message = out_path + " (MAT v7.3: load('" + fs::path(out_path).filename().string() +
                  "') in MATLAB, h5py in Python; docs/data-formats.md)";
  } catch (const std::exception& e) {
    res.message = "run.mat not written: " + std::string(e.what());
  }
  return res;
}

}  // namespace scantwin::io::mat
