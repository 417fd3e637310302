// Writes a socp::Problem as the triplet text files the ECOS (R) and CVXOPT (Python) benchmark scripts
// read: BASE.G.txt (1-based "i j v"), BASE.h.txt, BASE.c.txt, BASE.dims.txt ("l nq m n", then the cone
// sizes). Only inequality-form problems (no A x = b rows): the CCP subproblems have none.
#pragma once

#include <cstdio>
#include <stdexcept>
#include <string>

#include "designer/socp/problem.h"

namespace scantwin::bench {

inline void export_triplets(const socp::Problem& P, const std::string& base) {
  if (P.A.rows() != 0) throw std::invalid_argument("export_triplets: equality rows are not supported");
  auto open = [](const std::string& p) {
    FILE* f = std::fopen(p.c_str(), "w");
    if (!f) throw std::runtime_error("cannot write " + p);
    return f;
  };
  FILE* f = open(base + ".G.txt");
  for (int j = 0; j < P.G.outerSize(); ++j)
    for (Eigen::SparseMatrix<double>::InnerIterator e(P.G, j); e; ++e)
      std::fprintf(f, "%ld %d %.17g\n", static_cast<long>(e.row()) + 1, j + 1, e.value());
  std::fclose(f);
  f = open(base + ".h.txt");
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
}

}  // namespace scantwin::bench
