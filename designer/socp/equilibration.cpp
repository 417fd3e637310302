#include "designer/socp/equilibration.h"

#include <algorithm>
#include <cmath>

namespace scantwin::socp {

namespace {
using RowIter = Eigen::SparseMatrix<double, Eigen::RowMajor>::InnerIterator;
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
  S.Gr = P.G;  // row-major copy of the caller's column-major G
  S.A.makeCompressed();
  S.Gr.makeCompressed();
  S.D = Eigen::VectorXd::Ones(n);
  S.EA = Eigen::VectorXd::Ones(p);
  S.EG = Eigen::VectorXd::Ones(m);
  // Work vectors allocated once for all passes (a fresh m-vector per pass is fresh, unfaulted memory).
  Eigen::VectorXd dcol(n), ea(p), eg(m), cmax(n), ramax(p), rgmax(m);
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
    for (int i = 0; i < m; ++i) {
      double rmax = 0.0;
      for (RowIter e(S.Gr, i); e; ++e) {
        const double v = std::abs(e.value());
        cmax[e.col()] = std::max(cmax[e.col()], v);
        rmax = std::max(rmax, v);
      }
      rgmax[i] = rmax;
    }
    for (int j = 0; j < n; ++j) dcol[j] = clamp_scale(cmax[j]);
    for (int i = 0; i < p; ++i) ea[i] = clamp_scale(ramax[i]);
    for (int i = 0; i < S.cones.num_nonneg; ++i) eg[i] = clamp_scale(rgmax[i]);
    for (int k = 0; k < S.cones.num_soc(); ++k) {
      const int o = S.cones.soc_offsets[k], q = S.cones.soc_dims[k];
      const double mx = rgmax.segment(o, q).maxCoeff();
      eg.segment(o, q).setConstant(clamp_scale(mx));
    }
    for (int j = 0; j < n; ++j)
      for (Eigen::SparseMatrix<double>::InnerIterator e(S.A, j); e; ++e) e.valueRef() *= ea[e.row()] * dcol[j];
    for (int i = 0; i < m; ++i)
      for (RowIter e(S.Gr, i); e; ++e) e.valueRef() *= eg[i] * dcol[e.col()];
    S.D.array() *= dcol.array();
    S.EA.array() *= ea.array();
    S.EG.array() *= eg.array();
  }
  S.EG_inv = S.EG.cwiseInverse();
  S.b = S.EA.cwiseProduct(P.b);
  S.h = S.EG.cwiseProduct(P.h);
  S.c = S.D.cwiseProduct(P.c);
  return S;
}

}  // namespace scantwin::socp
