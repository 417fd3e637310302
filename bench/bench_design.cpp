// Benchmark of the peak-filter design on a case directory (default: tests/data/public_paperlike).
//
//   bench_design [CASE_DIR] [--repeat N] [--full-subproblems] [--export-cbf DIR]
//
// Times (wall clock, min and median over N repeats):
//   optimization  the whole bisection + CCP (all SOCP subproblems) on the prepared DesignGrid (N = 1000 points)
//   spectra       DTFT of every region at the FRF points + eq. 10 disturbance estimate
//   grid          DesignGrid (L0, Perron roots, crossover)
//   eq29          the eq. 29 prediction (FFTW, all regions)
// and with --export-cbf the time to write every subproblem of one design as CBF.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "designer/core/design.h"
#include "designer/io/design_yaml.h"
#include "designer/core/disturbance.h"
#include "designer/core/prediction.h"
#include "designer/io/cbf.h"
#include "designer/core/spectra.h"
#include "twin/io/data_files.h"

using namespace scantwin;
using namespace scantwin::designer;
using Clock = std::chrono::steady_clock;

namespace {
double secs(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }
void report(const char* what, std::vector<double> t) {
  std::sort(t.begin(), t.end());
  std::printf("%-14s min %9.3f ms   median %9.3f ms   (n = %zu)\n", what, t.front() * 1e3, t[t.size() / 2] * 1e3, t.size());
}
}  // namespace

int main(int argc, char** argv) {
  std::string dir = "tests/data/public_paperlike", export_dir;
  int repeat = 5;
  bool full_subproblems = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--repeat" && i + 1 < argc) repeat = std::max(1, std::atoi(argv[++i]));
    else if (a == "--full-subproblems") full_subproblems = true;  // Options::ccp_constraint_generation = false
    else if (a == "--export-cbf" && i + 1 < argc) export_dir = argv[++i];
    else if (!a.empty() && a[0] != '-') dir = a;
    else {
      std::fprintf(stderr, "usage: bench_design [CASE_DIR] [--repeat N] [--full-subproblems] [--export-cbf DIR]\n"
                           "  CASE_DIR holds plant.csv, controller.csv, errors.csv [, design.yaml]"
                           " (default tests/data/public_paperlike)\n");
      return a == "--help" ? 0 : 2;
    }
  }
  try {
    DesignInput in;
    in.plant = io::read_plant_csv(dir + "/plant.csv");
    in.controller = io::read_controller_csv(dir + "/controller.csv", {&in.plant.freq_hz, "plant.csv"});
    in.errors = io::read_errors_csv(dir + "/errors.csv");
    in.axis = 0;
    Options o;
    if (std::filesystem::exists(dir + "/design.yaml")) o = load_design_yaml(dir + "/design.yaml");
    o.ccp_constraint_generation = !full_subproblems;

    std::vector<double> t_spec, t_grid, t_opt, t_solver, t_pred;
    DisturbanceSpectrum d;
    DesignResult last;
    for (int r = 0; r < repeat; ++r) {
      auto t = Clock::now();
      const RegionSpectra s = region_spectra_at(in.errors, in.plant.freq_hz);
      d = estimate_disturbance(in.plant, in.controller, s);
      const auto avg = average_amplitude(s);
      const PeakEstimate peak = find_peak(in.plant.freq_hz, avg, in.axis, o.peak_band_hz);
      t_spec.push_back(secs(t));
      t = Clock::now();
      const DesignGrid g = make_design_grid(in.plant, in.controller, d, in.axis, peak.omega_rad_s, o);
      t_grid.push_back(secs(t));
      DesignResult res;
      t = Clock::now();
      optimize_alpha(g, o, res);
      t_opt.push_back(secs(t));
      t_solver.push_back(res.timings.solver_s);
      t = Clock::now();
      Eq29Predictor pred(in.plant, in.controller);
      const Vec6 rms = pooled_rms(pred.predict(in.errors, in.axis, res.filter));
      t_pred.push_back(secs(t));
      (void)rms;
      last = res;
    }
    std::printf("case %s: %zu FRF points, %zu regions\n", dir.c_str(), in.plant.size(), in.errors.regions.size());
    std::printf("result: %s\n", last.brief_report().c_str());
    std::printf("        %d alpha steps, %d SOCPs (%.3f ms per SOCP in the solver)\n", last.iterations.alpha_steps,
                last.iterations.socp_total, last.timings.solver_s * 1e3 / std::max(1, last.iterations.socp_total));
    report("optimization", t_opt);
    report("  of it solver", t_solver);
    report("spectra+eq10", t_spec);
    report("grid", t_grid);
    report("eq29", t_pred);

    if (!export_dir.empty()) {
      std::filesystem::create_directories(export_dir);
      int files = 0;
      double t_write = 0.0;
      DesignHooks hooks;
      hooks.predict_rms = false;
      hooks.on_subproblem = [&](const Subproblem& sp, int step, int it) {
        char name[64];
        std::snprintf(name, sizeof name, "/step%03d_ccp%03d.cbf", step, it);
        const auto t = Clock::now();
        socp::write_cbf(sp.problem, export_dir + name);
        t_write += secs(t);
        ++files;
      };
      design_peak_filter(in, o, hooks);
      std::printf("export-cbf    %d files in %s, %.3f ms writing\n", files, export_dir.c_str(), t_write * 1e3);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_design: %s\n", e.what());
    return 2;
  }
  return 0;
}
