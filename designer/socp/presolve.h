// Dependent equality rows: found by a rank-revealing sparse QR (SuiteSparseQR) of A' and removed, so
// that the normal equations see a full-rank A. Without this, the y block of the regularized normal
// equations is singular along null(A') up to the static regularization: y grows like 1/reg along it,
// the relative dual residual (divided by ||y||) looks small, and a problem could be called solved with
// primal and dual objectives that disagree (tests/data/socp/general/dup_rows_*.cbf).
#pragma once

#include <vector>

#include <Eigen/Dense>

#include "designer/socp/problem.h"

namespace scantwin::socp {

struct EqualityPresolve {
  // Rows of A kept (ascending), all rows when A has full row rank (then nothing else is set).
  std::vector<int> kept;
  bool reduced = false;       // some rows are dependent on the kept ones and consistent with them
  bool inconsistent = false;  // b is not in the range of A: y_certificate has A'y = 0, b'y = -1
  Eigen::VectorXd y_certificate;
};

// A with p = 0 rows: nothing to do (kept empty, reduced false). The rank decision is SuiteSparseQR's
// default tolerance on A' (20 (n + p) eps times the largest column norm); a dependent row whose b
// differs from the kept rows' combination by more than 1e-9 (1 + |b|) (relative to the rows' scale)
// makes the problem inconsistent. Throws std::runtime_error if SuiteSparseQR fails (out of memory).
EqualityPresolve presolve_equalities(const Problem& P);

}  // namespace scantwin::socp
