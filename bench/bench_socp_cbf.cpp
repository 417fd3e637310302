// SOCP benchmark on CBF files, e.g. the CCP subproblems of a real design exported with
// `designer design ... --export-cbf DIR` (bench/socp/run_public_case.sh does this for the public case).
//   bench_socp_cbf --export CBF_DIR OUT_DIR     write every CBF_DIR/*.cbf as triplet files for the ECOS /
//                                                CVXOPT scripts (OUT_DIR/NAME.*), print the names
//   bench_socp_cbf --case FILE.cbf [--reps R] [--tol T]
//                                                solve with our solver, min over R repetitions; one line in
//                                                bench_socp's format (its N column: 0, unknown from the file)
// Run by hand, never part of ctest.
#include <algorithm>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <string>
#include <vector>

#include "bench/socp/triplet_export.h"
#include "designer/socp/cbf.h"
#include "designer/socp/solver.h"

using namespace scantwin;
namespace fs = std::filesystem;

int main(int argc, char** argv) {
  std::string export_from, export_to, file;
  double tol = 1e-8;
  int reps = 3;
  const int points = 0;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--export") && i + 2 < argc) {
      export_from = argv[++i];
      export_to = argv[++i];
    } else if (!std::strcmp(argv[i], "--case") && i + 1 < argc) {
      file = argv[++i];
    } else if (!std::strcmp(argv[i], "--reps") && i + 1 < argc) {
      reps = std::max(1, std::atoi(argv[++i]));
    } else if (!std::strcmp(argv[i], "--tol") && i + 1 < argc) {
      tol = std::atof(argv[++i]);
    } else {
      std::fprintf(stderr, "usage: bench_socp_cbf --export CBF_DIR OUT_DIR | --case FILE.cbf [--reps R] [--tol T]\n");
      return 2;
    }
  }
  try {
    if (!export_from.empty()) {
      std::vector<fs::path> files;
      for (const auto& e : fs::directory_iterator(export_from))
        if (e.path().extension() == ".cbf") files.push_back(e.path());
      std::sort(files.begin(), files.end());
      if (files.empty()) {
        std::fprintf(stderr, "bench_socp_cbf: no .cbf file in %s\n", export_from.c_str());
        return 2;
      }
      fs::create_directories(export_to);
      for (const fs::path& f : files) {
        bench::export_triplets(socp::read_cbf(f.string()), (fs::path(export_to) / f.stem()).string());
        std::printf("%s\n", f.stem().c_str());
      }
      return 0;
    }
    if (file.empty()) {
      std::fprintf(stderr, "bench_socp_cbf: give --export or --case (see the header of bench/bench_socp_cbf.cpp)\n");
      return 2;
    }
    const socp::Problem P = socp::read_cbf(file);
    socp::Settings st;
    st.feastol = st.abstol = st.reltol = tol;
    socp::Result best;
    double tmin = 1e300, cpumin = 1e300;
    for (int r = 0; r < reps; ++r) {
      const std::clock_t c0 = std::clock();
      socp::Result res = socp::solve(P, st);
      cpumin = std::min(cpumin, static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC);
      if (res.solve_time_s < tmin) {
        tmin = res.solve_time_s;
        best = std::move(res);
      }
    }
    std::printf("%-8s %7d %5d %9zu %10s %5d %18.12f %10.5f %10.2e %10.2e %10.5f %7d %7d\n",
                fs::path(file).stem().c_str(), points, P.num_variables(), P.soc_dims.size(),
                socp::to_string(best.status), best.iterations, best.primal_objective, tmin, best.primal_residual,
                best.gap, cpumin, best.linear_solves, best.refinement_steps);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_socp_cbf: %s\n", e.what());
    return 2;
  }
  return 0;
}
