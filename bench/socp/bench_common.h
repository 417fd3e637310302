// Shared by the SOCP benchmarks (bench_socp, bench_socp_cbf): the triplet export for the ECOS / CVXOPT
// scripts, the timed solve and the one-line result row that bench/socp/make_table.py reads.
#pragma once

#include <algorithm>
#include <cstdio>
#include <ctime>
#include <stdexcept>
#include <string>

#include <sys/resource.h>

#include "designer/socp/problem.h"
#include "designer/socp/solver.h"

namespace scantwin::bench {

// Writes a socp::Problem as the triplet text files the ECOS (R) and CVXOPT (Python) benchmark scripts
// read: BASE.G.txt (1-based "i j v"), BASE.h.txt, BASE.c.txt, BASE.dims.txt ("l nq m n", then the cone
// sizes). With equality rows (p > 0) also BASE.A.txt (1-based "i j v"), BASE.b.txt and BASE.p.txt ("p");
// without them (the CCP subproblems) exactly the files above.
inline void export_triplets(const socp::Problem& P, const std::string& base) {
  auto open = [](const std::string& p) {
    FILE* f = std::fopen(p.c_str(), "w");
    if (!f) throw std::runtime_error("cannot write " + p);
    return f;
  };
  auto write_triplets = [&](const Eigen::SparseMatrix<double>& M, const std::string& path) {
    FILE* t = open(path);
    for (int j = 0; j < M.outerSize(); ++j)
      for (Eigen::SparseMatrix<double>::InnerIterator e(M, j); e; ++e)
        std::fprintf(t, "%ld %d %.17g\n", static_cast<long>(e.row()) + 1, j + 1, e.value());
    std::fclose(t);
  };
  write_triplets(P.G, base + ".G.txt");
  FILE* f = open(base + ".h.txt");
  for (int i = 0; i < P.h.size(); ++i) std::fprintf(f, "%.17g\n", P.h[i]);
  std::fclose(f);
  f = open(base + ".c.txt");
  for (int i = 0; i < P.c.size(); ++i) std::fprintf(f, "%.17g\n", P.c[i]);
  std::fclose(f);
  f = open(base + ".dims.txt");
  std::fprintf(f, "%d %zu %ld %ld\n", P.num_nonneg, P.soc_dims.size(), static_cast<long>(P.G.rows()),
               static_cast<long>(P.G.cols()));
  for (int q : P.soc_dims) std::fprintf(f, "%d\n", q);
  std::fclose(f);
  if (P.A.rows() == 0) return;
  write_triplets(P.A, base + ".A.txt");
  f = open(base + ".b.txt");
  for (int i = 0; i < P.b.size(); ++i) std::fprintf(f, "%.17g\n", P.b[i]);
  std::fclose(f);
  f = open(base + ".p.txt");
  std::fprintf(f, "%ld\n", static_cast<long>(P.A.rows()));
  std::fclose(f);
}

struct TimedSolve {
  socp::Result best;           // the repetition with the smallest Result::solve_time_s
  double wall_s = 1e300;       // min over repetitions of Result::solve_time_s
  double cpu_s = 1e300;        // min over repetitions of the process CPU time (std::clock) of solve()
  long first_faults = 0;       // minor page faults of the first solve() (fresh memory; getrusage)
};

inline long minor_faults() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_minflt;
}

// Solves P `reps` times (each a full solve from scratch) and keeps the minima.
inline TimedSolve timed_solve(const socp::Problem& P, const socp::Settings& settings, int reps) {
  TimedSolve t;
  for (int r = 0; r < reps; ++r) {
    const long f0 = minor_faults();
    const std::clock_t c0 = std::clock();
    socp::Result res = socp::solve(P, settings);
    t.cpu_s = std::min(t.cpu_s, static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC);
    if (r == 0) t.first_faults = minor_faults() - f0;
    if (res.solve_time_s < t.wall_s) {
      t.wall_s = res.solve_time_s;
      t.best = std::move(res);
    }
  }
  return t;
}

// One result row: case N vars cones status iter objective time_s pres gap cpu_s solves refine faults.
inline void print_row(const std::string& name, int points, const socp::Problem& P, const TimedSolve& t) {
  std::printf("%-8s %7d %5d %9zu %10s %5d %18.12f %10.5f %10.2e %10.2e %10.5f %7d %7d %7ld\n", name.c_str(), points,
              P.num_variables(), P.soc_dims.size(), socp::to_string(t.best.status), t.best.iterations,
              t.best.primal_objective, t.wall_s, t.best.primal_residual, t.best.gap, t.cpu_s, t.best.linear_solves,
              t.best.refinement_steps, t.first_faults);
  std::fflush(stdout);
}

}  // namespace scantwin::bench
