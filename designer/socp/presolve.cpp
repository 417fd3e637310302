#include "designer/socp/presolve.h"

#include <SuiteSparseQR.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace scantwin::socp {

namespace {
struct Common {
  cholmod_common c;
  Common() {
    cholmod_l_start(&c);
    c.print = 0;
    c.error_handler = nullptr;
  }
  ~Common() { cholmod_l_finish(&c); }
};
}  // namespace

EqualityPresolve presolve_equalities(const Problem& P) {
  EqualityPresolve out;
  const int p = static_cast<int>(P.A.rows()), n = static_cast<int>(P.A.cols());
  if (p == 0) return out;
  // A' (n x p) as a CHOLMOD matrix: its columns are the rows of A.
  Eigen::SparseMatrix<double> At = P.A.transpose();
  At.makeCompressed();
  Common cc;
  cholmod_sparse* M = cholmod_l_allocate_sparse(n, p, At.nonZeros(), 1, 1, 0, CHOLMOD_REAL, &cc.c);
  if (!M) throw std::runtime_error("presolve_equalities: out of memory");
  auto* Mp = static_cast<SuiteSparse_long*>(M->p);
  auto* Mi = static_cast<SuiteSparse_long*>(M->i);
  auto* Mx = static_cast<double*>(M->x);
  for (int j = 0; j <= p; ++j) Mp[j] = At.outerIndexPtr()[j];
  for (Eigen::Index k = 0; k < At.nonZeros(); ++k) {
    Mi[k] = At.innerIndexPtr()[k];
    Mx[k] = At.valuePtr()[k];
  }
  cholmod_sparse* R = nullptr;
  SuiteSparse_long* E = nullptr;
  const SuiteSparse_long rank =
      SuiteSparseQR<double>(SPQR_ORDERING_DEFAULT, SPQR_DEFAULT_TOL, p, M, &R, &E, &cc.c);
  cholmod_l_free_sparse(&M, &cc.c);
  auto cleanup = [&] {
    if (R) cholmod_l_free_sparse(&R, &cc.c);
    if (E) cholmod_l_free(p, sizeof(SuiteSparse_long), E, &cc.c);
  };
  if (rank < 0 || !R) {
    cleanup();
    throw std::runtime_error("presolve_equalities: SuiteSparseQR failed");
  }
  out.kept.resize(p);
  for (int i = 0; i < p; ++i) out.kept[i] = i;
  if (rank >= p) {
    cleanup();
    return out;
  }
  // A' E = Q R with R = [R11 R12] in its first r rows (R11 r x r upper triangular): the rows E[0..r) of
  // A are independent, each row E[r + t] of A is their combination with coefficients R11^{-1} R12(:, t).
  const int r = static_cast<int>(rank);
  std::vector<int> perm(p);
  for (int i = 0; i < p; ++i) perm[i] = E ? static_cast<int>(E[i]) : i;
  // R11 sparse (r x r), R12 dense (r x (p - r)): only the few dependent columns are dense.
  std::vector<Eigen::Triplet<double>> t11;
  Eigen::MatrixXd R12 = Eigen::MatrixXd::Zero(r, p - r);
  std::vector<bool> has_diag(r, false);
  {
    const auto* Rp = static_cast<const SuiteSparse_long*>(R->p);
    const auto* Ri = static_cast<const SuiteSparse_long*>(R->i);
    const auto* Rx = static_cast<const double*>(R->x);
    for (int j = 0; j < p && j < static_cast<int>(R->ncol); ++j)
      for (SuiteSparse_long k = Rp[j]; k < Rp[j + 1]; ++k) {
        const int i = static_cast<int>(Ri[k]);
        if (i >= r) continue;
        if (j < r) {
          t11.emplace_back(i, j, Rx[k]);
          if (i == j && Rx[k] != 0.0) has_diag[i] = true;
        } else {
          R12(i, j - r) = Rx[k];
        }
      }
  }
  cleanup();
  for (int i = 0; i < r; ++i)
    if (!has_diag[i]) return out;  // not the expected form: keep every row
  Eigen::SparseMatrix<double> R11(r, r);
  R11.setFromTriplets(t11.begin(), t11.end());
  const Eigen::MatrixXd coef = R11.triangularView<Eigen::Upper>().solve(R12);  // r x (p - r)
  Eigen::VectorXd b_ind(r), b_dep(p - r);
  for (int i = 0; i < r; ++i) b_ind[i] = P.b[perm[i]];
  for (int t = 0; t < p - r; ++t) b_dep[t] = P.b[perm[r + t]];
  // Check the combination on the rows themselves (the QR's rank decision is a heuristic): each dependent
  // row must be reproduced to 1e-9 of its scale, else keep every row (the solver sees A as given).
  const Eigen::SparseMatrix<double, Eigen::RowMajor> Ar = P.A;
  for (int t = 0; t < p - r; ++t) {
    Eigen::VectorXd diff = Eigen::VectorXd::Zero(n);
    double scale = 0.0;
    for (Eigen::SparseMatrix<double, Eigen::RowMajor>::InnerIterator e(Ar, perm[r + t]); e; ++e) {
      diff[e.col()] += e.value();
      scale = std::max(scale, std::abs(e.value()));
    }
    for (int i = 0; i < r; ++i) {
      if (coef(i, t) == 0.0) continue;
      for (Eigen::SparseMatrix<double, Eigen::RowMajor>::InnerIterator e(Ar, perm[i]); e; ++e) {
        diff[e.col()] -= coef(i, t) * e.value();
        scale = std::max(scale, std::abs(coef(i, t) * e.value()));
      }
    }
    if (diff.cwiseAbs().maxCoeff() > 1e-9 * std::max(scale, 1e-300)) return out;
  }
  // b_dep - coef' b_ind: zero for a consistent system.
  const Eigen::VectorXd d = b_dep - coef.transpose() * b_ind;
  double bscale = 1.0 + b_dep.cwiseAbs().maxCoeff();
  for (int t = 0; t < p - r; ++t) bscale = std::max(bscale, 1.0 + (coef.col(t).cwiseAbs().transpose() * b_ind.cwiseAbs()));
  if (d.cwiseAbs().maxCoeff() > 1e-9 * bscale) {
    // y = [-coef d; d] (in E's order) has A'y = 0 and b'y = d'd > 0; scaled to b'y = -1.
    out.inconsistent = true;
    out.y_certificate = Eigen::VectorXd::Zero(p);
    const Eigen::VectorXd yi = -(coef * d);
    for (int i = 0; i < r; ++i) out.y_certificate[perm[i]] = yi[i];
    for (int t = 0; t < p - r; ++t) out.y_certificate[perm[r + t]] = d[t];
    out.y_certificate *= -1.0 / d.squaredNorm();
    return out;
  }
  out.reduced = true;
  out.kept.assign(perm.begin(), perm.begin() + r);
  std::sort(out.kept.begin(), out.kept.end());
  return out;
}

}  // namespace scantwin::socp
