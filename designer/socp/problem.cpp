#include "designer/socp/problem.h"

#include <cmath>
#include <numeric>
#include <stdexcept>

namespace scantwin::socp {

namespace {
bool all_finite(const Eigen::SparseMatrix<double>& M) {
  for (int k = 0; k < M.outerSize(); ++k)
    for (Eigen::SparseMatrix<double>::InnerIterator it(M, k); it; ++it)
      if (!std::isfinite(it.value())) return false;
  return true;
}
}  // namespace

void Problem::validate() const {
  const long n = c.size();
  if (n < 1) throw std::invalid_argument("socp::Problem: no variables");
  if (A.cols() != n || A.rows() != b.size())
    throw std::invalid_argument("socp::Problem: A must be p x n with p = size(b)");
  if (G.cols() != n || G.rows() != h.size())
    throw std::invalid_argument("socp::Problem: G must be m x n with m = size(h)");
  if (num_nonneg < 0) throw std::invalid_argument("socp::Problem: num_nonneg < 0");
  long rows = num_nonneg;
  for (int q : soc_dims) {
    if (q < 1) throw std::invalid_argument("socp::Problem: second-order cone of dimension < 1");
    rows += q;
  }
  if (rows != h.size())
    throw std::invalid_argument("socp::Problem: num_nonneg + sum(soc_dims) must equal rows of G");
  if (!c.allFinite() || !b.allFinite() || !h.allFinite() || !all_finite(A) || !all_finite(G))
    throw std::invalid_argument("socp::Problem: non-finite entry in c, A, b, G or h");
}

}  // namespace scantwin::socp
