// Second-order cone program in the standard form our solver takes:
//
//   minimize    c' x
//   subject to  A x = b
//               G x + s = h,  s in K = R_+^{num_nonneg} x Q^{soc_dims[0]} x ... x Q^{soc_dims[J-1]}
//
// Q^q = { (t, u) in R x R^{q-1} : t >= ||u||_2 } (first entry is the bound, as in ECOS and CBF's Q).
// Rows of G/h: first the num_nonneg orthant rows, then each cone's rows contiguously.
#pragma once

#include <Eigen/Dense>
#include <Eigen/SparseCore>
#include <string>
#include <vector>

namespace scantwin::socp {

struct Problem {
  Eigen::VectorXd c;                 // n
  Eigen::SparseMatrix<double> A;     // p x n (p may be 0)
  Eigen::VectorXd b;                 // p
  Eigen::SparseMatrix<double> G;     // m x n
  Eigen::VectorXd h;                 // m
  int num_nonneg = 0;                // l: rows of the nonnegative orthant
  std::vector<int> soc_dims;         // dimension of each second-order cone (>= 1)

  int num_variables() const { return static_cast<int>(c.size()); }
  int num_equalities() const { return static_cast<int>(b.size()); }
  int num_cone_rows() const { return static_cast<int>(h.size()); }
  // Throws std::invalid_argument naming the first inconsistency (sizes, non-finite data, cone dims).
  void validate() const;
};

}  // namespace scantwin::socp
