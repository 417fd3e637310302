// SOCP benchmark on CBF files, e.g. the CCP subproblems of a real design exported with
// `designer design ... --export-cbf DIR` (bench/socp/run_public_case.sh does this for the public case).
//   bench_socp_cbf --export CBF_DIR OUT_DIR     write every CBF_DIR/*.cbf as triplet files for the ECOS /
//                                                CVXOPT scripts (OUT_DIR/NAME.*), print the names
//   bench_socp_cbf --case FILE.cbf [--reps R] [--tol T] [--kkt auto|normal|full] [--verbose]
//                                                solve with our solver, min over R repetitions; one line in
//                                                bench_socp's format (its N column: 0, unknown from the file);
//                                                --kkt forces the Newton system (Settings::kkt_path), --verbose
//                                                logs the iterations on stderr
// Run by hand, never part of ctest.
#include <algorithm>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <string>
#include <vector>

#include "bench/socp/bench_common.h"
#include "designer/io/cbf.h"
#include "designer/socp/solver.h"

using namespace scantwin;
namespace fs = std::filesystem;

int main(int argc, char** argv) {
  std::string export_from, export_to, file;
  double tol = 1e-8;
  int reps = 3;
  const int points = 0;
  socp::KktPath path = socp::KktPath::Auto;
  bool verbose = false;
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
    } else if (!std::strcmp(argv[i], "--kkt") && i + 1 < argc) {
      const std::string k = argv[++i];
      if (k != "auto" && k != "normal" && k != "full") {
        std::fprintf(stderr, "bench_socp_cbf: --kkt takes auto, normal or full, not '%s'\n", k.c_str());
        return 2;
      }
      path = k == "normal" ? socp::KktPath::NormalEquations : k == "full" ? socp::KktPath::FullKkt : socp::KktPath::Auto;
    } else if (!std::strcmp(argv[i], "--verbose")) {
      verbose = true;
    } else {
      std::fprintf(stderr, "usage: bench_socp_cbf --export CBF_DIR OUT_DIR | --case FILE.cbf [--reps R] [--tol T] [--kkt auto|normal|full] [--verbose]\n");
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
    st.kkt_path = path;
    st.verbose = verbose;
    st.log_file = stderr;
    bench::print_row(fs::path(file).stem().string(), points, P, bench::timed_solve(P, st, reps));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_socp_cbf: %s\n", e.what());
    return 2;
  }
  return 0;
}
