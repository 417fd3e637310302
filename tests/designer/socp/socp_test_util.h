// Helpers for the SOCP tests: problem construction from dense data and an independent KKT check of a
// Result against the Problem (no solver internals are used).
#pragma once

#include <Eigen/Dense>
#include <Eigen/SparseCore>
#include <algorithm>
#include <cmath>
#include <vector>

#include "designer/socp/problem.h"
#include "designer/socp/result.h"

namespace socp_test {

using scantwin::socp::Problem;
using scantwin::socp::Result;

inline Problem make_problem(const Eigen::VectorXd& c, const Eigen::MatrixXd& A, const Eigen::VectorXd& b,
                            const Eigen::MatrixXd& G, const Eigen::VectorXd& h, int l, std::vector<int> socs) {
  Problem P;
  P.c = c;
  P.A = A.sparseView();
  P.b = b;
  P.G = G.sparseView();
  P.h = h;
  P.num_nonneg = l;
  P.soc_dims = std::move(socs);
  return P;
}

// Smallest "eigenvalue" of u w.r.t. the cone of P: min(u_i (orthant), u0 - ||u1|| (SOC)).
inline double cone_margin(const Problem& P, const Eigen::VectorXd& u) {
  double m = INFINITY;
  for (int i = 0; i < P.num_nonneg; ++i) m = std::min(m, u[i]);
  int o = P.num_nonneg;
  for (int q : P.soc_dims) {
    m = std::min(m, u[o] - u.segment(o + 1, q - 1).norm());
    o += q;
  }
  return m;
}

struct KktErrors {
  double primal_eq = 0, primal_cone = 0, dual = 0, gap = 0, s_margin = 0, z_margin = 0;
};

// Absolute KKT errors of (x, y, z, s): ||Ax - b||_inf, ||Gx + s - h||_inf, ||A'y + G'z + c||_inf, |s'z|,
// cone margins of s and z (>= 0 means inside).
inline KktErrors kkt_errors(const Problem& P, const Result& r) {
  KktErrors e;
  const Eigen::MatrixXd A(P.A), G(P.G);
  e.primal_eq = P.b.size() ? (A * r.x - P.b).lpNorm<Eigen::Infinity>() : 0.0;
  e.primal_cone = (G * r.x + r.s - P.h).lpNorm<Eigen::Infinity>();
  Eigen::VectorXd d = G.transpose() * r.z + P.c;
  if (P.b.size()) d += A.transpose() * r.y;
  e.dual = d.lpNorm<Eigen::Infinity>();
  e.gap = std::abs(r.s.dot(r.z));
  e.s_margin = cone_margin(P, r.s);
  e.z_margin = cone_margin(P, r.z);
  return e;
}

}  // namespace socp_test
