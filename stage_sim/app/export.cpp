#include "stage_sim/app/export.h"

#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <system_error>
#include <unistd.h>

#include "stage_sim/scenario/scenario_yaml.h"
#include "twin/io/data_files.h"

namespace scantwin::stage_sim {

namespace fs = std::filesystem;
const char* version();

void ExportOptions::validate() const {
  if (scenario_file.empty()) throw std::invalid_argument("--scenario: a scenario file is required");
  if (out_dir.empty()) throw std::invalid_argument("--out: an output directory is required");
}

namespace {

// The identification, the scan and the files, written into tmp and then moved into out.
ExportSummary export_into(const twin::Scenario& s, const fs::path& out, const fs::path& tmp, bool progress,
                          const std::string& source) {
  ExportSummary sum;
  sum.out_dir = out.string();
  if (progress) std::fprintf(stderr, "stage_sim: identification experiment (6 x %d periods of %.1f s)\n",
                             s.identification.skip_periods + s.identification.measure_periods,
                             s.identification.period_s);
  const twin::IdentificationResult id = twin::identify_plant(s);
  sum.identification_wall_s = id.wall_s;
  sum.identification_simulated_s = id.simulated_s;
  double cmin = 1.0;
  for (const auto& c : id.measured.coherence) cmin = std::min(cmin, c.diagonal().minCoeff());
  sum.min_diag_coherence = cmin;
  const PlantFrf model = twin::analytic_discrete_frf(s, id.measured.freq_hz);
  twin::DiagonalController ctrl(s.controller);
  ControllerFrf cfrf;
  cfrf.freq_hz = id.measured.freq_hz;
  for (double f : cfrf.freq_hz) cfrf.C.push_back(ctrl.discrete_frf(f));

  if (progress) std::fprintf(stderr, "stage_sim: scan without peak filter (%d regions)\n", s.scan.regions);
  twin::ScanSimOptions so;
  so.progress = progress;
  so.record_control = false;
  const twin::ScanResult scan = twin::simulate_scan(s, so);
  sum.scan_wall_s = scan.wall_s;
  sum.scan_simulated_s = scan.simulated_s;
  sum.rms_count = scan.rms_count;

  // Written into the sibling temporary directory, then the files are moved into out.
  std::error_code ec;
  try {
    io::Metadata meta = {{"source", "ScanTwin stage_sim " + std::string(version())},
                         {"scenario", s.name + (source.empty() ? "" : " (" + source + ")")},
                         {"seed", std::to_string(s.seed)}};
    io::Metadata pm = meta;
    pm.push_back({"estimate", "closed-loop multisine, P = Y U^-1 per line, interpolated (log|P|, phase) in log f"});
    pm.push_back({"min_diagonal_coherence", std::to_string(cmin)});
    io::write_plant_csv((tmp / "plant.csv").string(), id.measured, pm);
    io::Metadata mm = meta;
    mm.push_back({"estimate", "analytic: exact ZOH discretization of the plant model incl. delay, P(e^{j w Ts})"});
    io::write_plant_csv((tmp / "plant_model.csv").string(), model, mm);
    io::Metadata cm = meta;
    cm.push_back({"estimate", "realized discrete controller C(e^{j w Ts})"});
    io::write_controller_csv((tmp / "controller.csv").string(), cfrf, cm);
    io::Metadata em = meta;
    em.push_back({"peak_filter", "none"});
    em.push_back({"record_rate_hz", std::to_string(s.record_rate_hz)});
    io::write_errors_csv((tmp / "errors.csv").string(), scan.errors, em);
    write_resolved_scenario((tmp / "scenario.resolved.yaml").string(), s);
    fs::create_directories(out, ec);
    if (ec || !fs::is_directory(out)) throw std::runtime_error(out.string() + ": cannot create the output directory");
    for (const char* f : {"plant.csv", "plant_model.csv", "controller.csv", "errors.csv", "scenario.resolved.yaml"}) {
      fs::rename(tmp / f, out / f, ec);
      if (ec) throw std::runtime_error((out / f).string() + ": cannot move into place: " + ec.message());
    }
    fs::remove_all(tmp, ec);
  } catch (const std::runtime_error& e) {
    // A write that failed (disk full, the file size limit): exit 2 like the designer's "cannot write";
    // export_scenario removes the temporary directory.
    throw std::invalid_argument("--out " + out.string() + ": cannot write the data set: " + e.what());
  }
  return sum;
}

}  // namespace

ExportSummary export_scenario(const twin::Scenario& s, const std::string& out_dir, bool progress,
                              const std::string& source) {
  s.validate();
  // A bad --out is the caller's mistake: say so before the long computation. The temporary
  // directory the files are written to is made now, so "cannot create" is found before simulating.
  const fs::path out(out_dir);
  const fs::path parent = out.has_parent_path() ? out.parent_path() : fs::path(".");
  const fs::path tmp = parent / (out.filename().string() + ".partial-" + std::to_string(::getpid()));
  std::error_code ec;
  if (fs::exists(out, ec) && !fs::is_directory(out, ec))
    throw std::invalid_argument("--out " + out_dir + ": exists and is not a directory");
  if (fs::is_directory(out, ec) && ::access(out.c_str(), W_OK) != 0)
    throw std::invalid_argument("--out " + out_dir + ": the directory is not writable");
  fs::remove_all(tmp, ec);
  ec.clear();
  fs::create_directories(parent, ec);
  if (!ec) fs::create_directories(tmp, ec);
  if (ec || !fs::is_directory(tmp, ec))
    throw std::invalid_argument("--out " + out_dir + ": cannot create a directory here" +
                                (ec ? ": " + ec.message() : std::string()));
  try {
    return export_into(s, out, tmp, progress, source);
  } catch (...) {
    fs::remove_all(tmp, ec);
    throw;
  }
}

ExportSummary run_export(const ExportOptions& o) {
  o.validate();
  const twin::Scenario s = load_scenario_file(o.scenario_file);
  return export_scenario(s, o.out_dir, o.progress, o.scenario_file);
}

}  // namespace scantwin::stage_sim
