#include "designer/socp/equilibration.h"

#include <algorithm>
#include <cmath>
#include <new>
#include <vector>

namespace scantwin::socp {

namespace {
double clamp_scale(double maxabs) {
  if (!(maxabs > 0.0)) return 1.0;
  return std::clamp(1.0 / std::sqrt(maxabs), 1e-4, 1e4);
}
}  // namespace

ScaledProblem equilibrate(const Problem& P, int iterations) {
  ScaledProblem S;
  S.cones = ConeLayout(P.num_nonneg, P.soc_dims);
  const int n = P.num_variables(), p = P.num_equalities(), m = P.num_cone_rows();
  S.A = P.A;
  S.A.makeCompressed();
  // Row-major copy of the caller's column-major G (the layout Eigen's conversion gives: each row's
  // entries in ascending columns, explicit zeros kept), into huge-page storage.
  const Eigen::Index nnz = P.G.nonZeros();
  S.gr_outer.assign(static_cast<size_t>(m) + 1, 0);
  S.gr_inner.resize(static_cast<size_t>(nnz));
  S.gr_values.resize(static_cast<size_t>(nnz));
  int* outer = S.gr_outer.data();
  for (int j = 0; j < P.G.outerSize(); ++j)
    for (Eigen::SparseMatrix<double>::InnerIterator e(P.G, j); e; ++e) ++outer[e.row() + 1];
  for (int i = 0; i < m; ++i) outer[i + 1] += outer[i];
  for (int j = 0; j < P.G.outerSize(); ++j)  // outer[i] is row i's cursor here ...
    for (Eigen::SparseMatrix<double>::InnerIterator e(P.G, j); e; ++e) {
      const int k = outer[e.row()]++;
      S.gr_inner[static_cast<size_t>(k)] = j;
      S.gr_values[static_cast<size_t>(k)] = e.value();
    }
  for (int i = m; i > 0; --i) outer[i] = outer[i - 1];  // ... and back to its start
  outer[0] = 0;
  new (&S.Gr) ScaledProblem::RowMajorMap(m, n, nnz, outer, S.gr_inner.data(), S.gr_values.data());
  const int* gi = S.gr_inner.data();
  double* gv = S.gr_values.data();
  S.D = Eigen::VectorXd::Ones(n);
  S.EA = Eigen::VectorXd::Ones(p);
  // Scales of G's rows per block (an orthant row or a whole second-order cone: one scale per cone, so
  // cones stay cones), l + J entries; expanded to the m rows at the end.
  const ConeLayout& K = S.cones;
  const int l = K.num_nonneg, nb = l + K.num_soc();
  auto block_rows = [&](int b, int& r0, int& r1) {
    r0 = b < l ? b : K.soc_offsets[b - l];
    r1 = b < l ? b + 1 : r0 + K.soc_dims[b - l];
  };
  // The kept per-row and per-block arrays first, then the per-block scratch on huge pages too (in a
  // solve's arena the scratch is then the last block carved when freed, and its memory is reused).
  S.block_store.resize(2 * static_cast<size_t>(nb));
  S.row_store.resize(static_cast<size_t>(m));
  std::vector<double, HugePageAllocator<double>> egb(nb, 1.0), eb(nb), rbmax(nb);
  Eigen::VectorXd dcol(n), ea(p), cmax(n), ramax(p);
  for (int it = 0; it < iterations; ++it) {
    // Column and row maxima of the current scaled [A; G].
    cmax.setZero();
    ramax.setZero();
    for (int j = 0; j < n; ++j) {
      for (Eigen::SparseMatrix<double>::InnerIterator e(S.A, j); e; ++e) {
        const double v = std::abs(e.value());
        cmax[j] = std::max(cmax[j], v);
        ramax[e.row()] = std::max(ramax[e.row()], v);
      }
    }
    for (int b = 0; b < nb; ++b) {
      int r0 = 0, r1 = 0;
      block_rows(b, r0, r1);
      double rmax = 0.0;
      for (int k = outer[r0]; k < outer[r1]; ++k) {  // rows r0 .. r1 - 1, columns ascending in each
        const double v = std::abs(gv[k]);
        cmax[gi[k]] = std::max(cmax[gi[k]], v);
        rmax = std::max(rmax, v);
      }
      rbmax[b] = rmax;
    }
    for (int j = 0; j < n; ++j) dcol[j] = clamp_scale(cmax[j]);
    for (int i = 0; i < p; ++i) ea[i] = clamp_scale(ramax[i]);
    for (int b = 0; b < nb; ++b) eb[b] = clamp_scale(rbmax[b]);
    for (int j = 0; j < n; ++j)
      for (Eigen::SparseMatrix<double>::InnerIterator e(S.A, j); e; ++e) e.valueRef() *= ea[e.row()] * dcol[j];
    for (int b = 0; b < nb; ++b) {
      int r0 = 0, r1 = 0;
      block_rows(b, r0, r1);
      for (int k = outer[r0]; k < outer[r1]; ++k) gv[k] *= eb[b] * dcol[gi[k]];
    }
    S.D.array() *= dcol.array();
    S.EA.array() *= ea.array();
    for (int b = 0; b < nb; ++b) egb[b] *= eb[b];
  }
  new (&S.EGb) Eigen::Map<Eigen::VectorXd>(S.block_store.data(), nb);
  new (&S.EGb_inv) Eigen::Map<Eigen::VectorXd>(S.block_store.data() + nb, nb);
  S.EGb = Eigen::Map<const Eigen::VectorXd>(egb.data(), nb);
  S.EGb_inv = S.EGb.cwiseInverse();
  new (&S.h) Eigen::Map<Eigen::VectorXd>(S.row_store.data(), m);
  for (int b = 0; b < nb; ++b) {
    int r0 = 0, r1 = 0;
    block_rows(b, r0, r1);
    for (int i = r0; i < r1; ++i) S.h[i] = egb[b] * P.h[i];
  }
  S.b = S.EA.cwiseProduct(P.b);
  S.c = S.D.cwiseProduct(P.c);
  return S;
}

}  // namespace scantwin::socp
