// Ruiz equilibration of [A; G] for the solver (scaled problem = what the iteration sees):
//   A~ = E_A A D,  G~ = E_G G D,  b~ = E_A b,  h~ = E_G h,  c~ = D c,
//   x = D x~,  y = E_A y~,  z = E_G z~,  s = E_G^{-1} s~.
// E_G is constant on each second-order cone block so that s~ in K <=> s in K.
#pragma once

#include <Eigen/Dense>
#include <Eigen/SparseCore>

#include <vector>

#include "designer/socp/cones.h"
#include "designer/socp/huge_alloc.h"
#include "designer/socp/problem.h"

namespace scantwin::socp {

struct ScaledProblem {
  Eigen::SparseMatrix<double> A;  // scaled, column-major
  // The scaled G, row-major only (one copy of the largest data: a cold solve's first touch of each
  // page is expensive): G x is a per-row gather, G' z a per-row scatter into the n sums, and one pass
  // over the rows does both (hsde_residuals). Each sum is taken in the same order as Eigen's
  // column-major products (rows ascending, columns ascending), so the results are the same.
  // Compressed storage in the arrays below (huge pages, reused by the next solve of the same shape:
  // an Eigen matrix of its own would be 25 MB of fresh 4 KiB pages per solve at N = 100,000).
  using RowMajorMap = Eigen::Map<Eigen::SparseMatrix<double, Eigen::RowMajor>>;
  RowMajorMap Gr{0, 0, 0, empty_outer(), nullptr, nullptr};
  Eigen::VectorXd b, c;
  Eigen::VectorXd D, EA;             // scale vectors (all ones if not equilibrated)
  // E_G is constant on each block (an orthant row or a whole cone): kept per block, l + J entries, with
  // its inverse (the residual norms divide by it every iteration).
  Eigen::Map<Eigen::VectorXd> EGb{nullptr, 0}, EGb_inv{nullptr, 0};
  // The scaled h (m entries). All of the m- and block-sized data on huge pages (huge_alloc.h: a cold
  // solve's first touch of each 4 KiB page is expensive).
  Eigen::Map<Eigen::VectorXd> h{nullptr, 0};
  std::vector<double, HugePageAllocator<double>> row_store;    // h
  std::vector<double, HugePageAllocator<double>> block_store;  // EGb, EGb_inv
  std::vector<int, HugePageAllocator<int>> gr_outer, gr_inner;  // Gr's compressed storage
  std::vector<double, HugePageAllocator<double>> gr_values;

  ScaledProblem() = default;
  // Move-constructible only: the maps point into the storage vectors, whose buffers a move keeps (a
  // copy or an assignment would alias or copy values into the wrong storage).
  ScaledProblem(ScaledProblem&&) = default;
  ScaledProblem(const ScaledProblem&) = delete;
  ScaledProblem& operator=(const ScaledProblem&) = delete;
  ScaledProblem& operator=(ScaledProblem&&) = delete;
  ConeLayout cones;

 private:
  static int* empty_outer() {  // the outer index of a 0 x 0 matrix (never written)
    static int zero[1] = {0};
    return zero;
  }
};

// Runs of 4-cone groups of the CCP shape (4 consecutive 3-dim cones whose rows have entries in the same
// two columns c0 < c1 only) with the scaled G's values in vector-lane order, dense (zeros stored):
// group g of a run covers cones soc0 + 4 g .. + 3, its 24 values at values + gval0 + 24 g, G[4 (3 a + i)
// + c] = column a, component i of cone c. Built by the CHOLMOD backend (its layout, kkt_cholmod.cpp);
// the residual pass takes these rows 4 cones at a time (termination.cpp). Runs in increasing soc0.
struct DenseGroups {
  struct Run {
    int soc0, ngroups, gval0, c0, c1;
  };
  std::vector<Run> runs;
  const double* values = nullptr;
};

// o[0 .. m) = G x through the row-major copy (one write per row, no zero fill + scatter).
inline void multiply_g_into(const ScaledProblem& P, const Eigen::VectorXd& x, double* o) {
  const auto& Gr = P.Gr;
  const auto* op = Gr.outerIndexPtr();
  const auto* ip = Gr.innerIndexPtr();
  const double* vp = Gr.valuePtr();
  const double* xp = x.data();
  for (Eigen::Index i = 0; i < Gr.rows(); ++i) {
    double acc = 0.0;
    for (auto k = op[i]; k < op[i + 1]; ++k) acc += vp[k] * xp[ip[k]];
    o[i] = acc;
  }
}

// iterations = 0 gives the identity scaling. Scale factors are clamped to [1e-4, 1e4] per pass (ECOS).
ScaledProblem equilibrate(const Problem& problem, int iterations);

}  // namespace scantwin::socp
