// SOCP benchmark: our interior-point solver on CCP-shaped problems (bench/socp/ccp_generator.h: 2 variables
// per filter, three 3-dim cones per frequency point, 3 linear rows per filter), N = 100 .. 100,000 and a
// 25-filter (50-variable) stack. Prints one line per case.
//   bench_socp [--tol T] [--case NAME] [--reps R] [--verbose]   solve (all cases, or one), min time over R
//     repetitions (--verbose: the solver's per-iteration log)
//   bench_socp --export DIR                          only write the problems as triplet text files
//     (G.txt 1-based "i j v", h.txt, c.txt, dims.txt) for the ECOS / CVXOPT scripts, and as CBF.
// Run by hand (bench/socp/run_bench.sh interleaves ours and ECOS per case), never part of ctest.
#include <algorithm>
#include <ctime>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include "bench/socp/ccp_generator.h"
#include "bench/socp/bench_common.h"
#include "designer/io/cbf.h"
#include "designer/socp/solver.h"

using namespace scantwin;


int main(int argc, char** argv) {
  std::string export_dir, only;
  double tol = 1e-8;
  int reps_override = 0;
  bool verbose = false, equilibrate = true;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--export") && i + 1 < argc) {
      export_dir = argv[++i];
    } else if (!std::strcmp(argv[i], "--tol") && i + 1 < argc) {
      tol = std::stod(argv[++i]);
    } else if (!std::strcmp(argv[i], "--case") && i + 1 < argc) {
      only = argv[++i];
    } else if (!std::strcmp(argv[i], "--no-equilibrate")) {
      equilibrate = false;
    } else if (!std::strcmp(argv[i], "--verbose")) {
      verbose = true;
    } else if (!std::strcmp(argv[i], "--reps") && i + 1 < argc) {
      reps_override = std::stoi(argv[++i]);
    } else {
      std::fprintf(stderr, "usage: bench_socp [--export DIR] [--tol T] [--case NAME] [--reps R] [--verbose]\n");
      return 2;
    }
  }
  struct Case {
    int N, filters, reps;
  };
  const std::vector<Case> cases = {{100, 1, 20}, {1000, 1, 10}, {10000, 1, 5}, {100000, 1, 3}, {1000, 25, 5}};
  if (export_dir.empty()) {
    std::printf("# solver=scantwin tol=%g; time_s = min over reps of Result::solve_time_s (wall, s), cpu_s = min\n"
                "# process CPU time (std::clock) of one solve() call; faults = minor page faults of the first solve\n",
                tol);
    std::printf("%-8s %7s %5s %9s %10s %5s %18s %10s %10s %10s %10s %7s %7s %7s\n", "case", "N", "vars", "cones",
                "status", "iter", "objective", "time_s", "pres", "gap", "cpu_s", "solves", "refine", "faults");
  }
  for (const Case& c : cases) {
    const std::string name = "ccp_N" + std::to_string(c.N) + "_F" + std::to_string(c.filters);
    if (!only.empty() && only != name) continue;
    const socp::Problem P = bench::make_ccp_problem({c.N, c.filters});
    if (!export_dir.empty()) {
      bench::export_triplets(P, export_dir + "/" + name);
      socp::write_cbf(P, export_dir + "/" + name + ".cbf");
      std::printf("%s\n", name.c_str());
      continue;
    }
    socp::Settings st;
    st.feastol = st.abstol = st.reltol = tol;
    st.verbose = verbose;
    st.equilibrate = equilibrate;
    const int reps = reps_override > 0 ? reps_override : c.reps;
    bench::print_row(name, c.N, P, bench::timed_solve(P, st, reps));
  }
  return 0;
}
