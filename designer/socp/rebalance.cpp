#include "designer/socp/rebalance.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace scantwin::socp {

namespace {
// ||u1|| and u0^2 - ||u1||^2 as (u0 - ||u1||)(u0 + ||u1||) (no cancellation of the squares).
double tail_norm(const double* u, int q) {
  double n2 = 0.0;
  for (int i = 1; i < q; ++i) n2 += u[i] * u[i];
  return std::sqrt(n2);
}
}  // namespace

void apply_boost(const Eigen::VectorXd& axis, double t, double* v, int q) {
  if (axis.size() != q - 1) throw std::logic_error("apply_boost: axis must have q - 1 entries");
  const double ch = std::cosh(t), sh = std::sinh(t);
  double nv = 0.0;
  for (int i = 1; i < q; ++i) nv += axis[i - 1] * v[i];
  const double v0 = v[0];
  v[0] = ch * v0 + sh * nv;
  const double coef = sh * v0 + (ch - 1.0) * nv;
  for (int i = 1; i < q; ++i) v[i] += coef * axis[i - 1];
}

double relative_margin(const double* s, const double* z, int q) {
  const double ns = tail_norm(s, q), nz = tail_norm(z, q);
  // sigma2 / sigma1 = (s0 - ||s1||) / (s0 + ||s1||), the same for z.
  return std::min((s[0] - ns) / (s[0] + ns), (z[0] - nz) / (z[0] + nz));
}

bool half_angle_boost(const double* s, const double* z, int q, ConeBoost& b) {
  if (q < 2) return false;
  const double ns = tail_norm(s, q), nz = tail_norm(z, q);
  const double sres = (s[0] - ns) * (s[0] + ns), zres = (z[0] - nz) * (z[0] + nz);
  if (!(sres > 0.0) || !(zres > 0.0)) return false;
  // NT point (cones.cpp, nt_block): wbar = (sbar + J zbar) / (2 gamma), sbar = s / sqrt(sres), ...
  const double snorm = std::sqrt(sres), znorm = std::sqrt(zres);
  double sz = 0.0;
  for (int i = 0; i < q; ++i) sz += s[i] * z[i];
  sz /= snorm * znorm;
  const double gamma = std::sqrt(0.5 * (1.0 + sz));
  Eigen::VectorXd w(q - 1);
  for (int i = 1; i < q; ++i) w[i - 1] = (s[i] / snorm - z[i] / znorm) / (2.0 * gamma);
  const double nw = w.norm();
  if (!(nw > 0.0) || !std::isfinite(nw)) return false;
  b.dim = q;
  b.axis = w / nw;
  b.theta = 0.5 * std::asinh(nw);
  return true;
}

Problem boosted_problem(const Problem& P, const std::vector<ConeBoost>& boosts) {
  Problem out = P;
  if (boosts.empty()) return out;
  const int m = P.num_cone_rows();
  std::vector<int> boost_of_row(m, -1);
  for (size_t k = 0; k < boosts.size(); ++k)
    for (int i = 0; i < boosts[k].dim; ++i) boost_of_row[boosts[k].offset + i] = static_cast<int>(k);
  const Eigen::SparseMatrix<double, Eigen::RowMajor> Gr = P.G;
  std::vector<Eigen::Triplet<double>> tr;
  tr.reserve(static_cast<size_t>(Gr.nonZeros()) + 8 * boosts.size());
  for (int r = 0; r < m; ++r)
    if (boost_of_row[r] < 0)
      for (Eigen::SparseMatrix<double, Eigen::RowMajor>::InnerIterator e(Gr, r); e; ++e)
        tr.emplace_back(r, static_cast<int>(e.col()), e.value());
  std::vector<int> cols;
  for (const ConeBoost& b : boosts) {
    const int q = b.dim, o = b.offset;
    // The cone's rows as a dense q x k block on the union of their columns, boosted column by column.
    cols.clear();
    for (int i = 0; i < q; ++i)
      for (Eigen::SparseMatrix<double, Eigen::RowMajor>::InnerIterator e(Gr, o + i); e; ++e)
        cols.push_back(static_cast<int>(e.col()));
    std::sort(cols.begin(), cols.end());
    cols.erase(std::unique(cols.begin(), cols.end()), cols.end());
    Eigen::MatrixXd blk = Eigen::MatrixXd::Zero(q, static_cast<Eigen::Index>(cols.size()));
    for (int i = 0; i < q; ++i)
      for (Eigen::SparseMatrix<double, Eigen::RowMajor>::InnerIterator e(Gr, o + i); e; ++e) {
        const auto c = std::lower_bound(cols.begin(), cols.end(), static_cast<int>(e.col())) - cols.begin();
        blk(i, c) = e.value();
      }
    for (Eigen::Index c = 0; c < blk.cols(); ++c) {
      apply_boost(b.axis, -b.theta, blk.col(c).data(), q);
      for (int i = 0; i < q; ++i)
        if (blk(i, c) != 0.0) tr.emplace_back(o + i, cols[static_cast<size_t>(c)], blk(i, c));
    }
    apply_boost(b.axis, -b.theta, out.h.data() + o, q);
  }
  out.G.resize(m, P.num_variables());
  out.G.setFromTriplets(tr.begin(), tr.end());
  return out;
}

void unboost_cone_vectors(const std::vector<ConeBoost>& boosts, Eigen::VectorXd& s, Eigen::VectorXd& z) {
  for (const ConeBoost& b : boosts) {
    apply_boost(b.axis, +b.theta, s.data() + b.offset, b.dim);  // B^{-1} = boost(+theta)
    apply_boost(b.axis, -b.theta, z.data() + b.offset, b.dim);  // B^T = B = boost(-theta)
  }
}

}  // namespace scantwin::socp
