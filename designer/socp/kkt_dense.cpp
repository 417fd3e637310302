// Dense reference KKT backend (tests only): forms the full (n + p + m) square matrix
//   [ dI  A'   G'   ]
//   [ A  -dI   0    ]
//   [ G   0   -W^2  ]
// explicitly (W^2 block by block from the arithmetic form) and factors it with Eigen's partial-pivot LU.
// It shares nothing with the normal-equation backend except the cone formulas, so agreement of the two
// is a check of the reduction, the assembly and the CHOLMOD use.
#include <Eigen/LU>
#include <memory>
#include <stdexcept>

#include "designer/socp/kkt.h"

namespace scantwin::socp {

namespace {

class DenseKktBackend final : public KktBackend {
 public:
  DenseKktBackend(const ScaledProblem& P, double reg) : KktBackend(P), reg_(reg) {
    n_ = static_cast<int>(P.c.size());
    p_ = static_cast<int>(P.b.size());
    m_ = P.cones.num_rows;
    if (static_cast<long>(n_) + p_ + m_ > 6000)
      throw std::invalid_argument("dense reference KKT backend: problem too large (n + p + m > 6000)");
  }

  bool do_factor(const NtScaling& W, const VecIn* /*rz_next: no reduction to take*/) override {
    const int N = n_ + p_ + m_;
    Eigen::MatrixXd K = Eigen::MatrixXd::Zero(N, N);
    K.topLeftCorner(n_, n_).diagonal().setConstant(reg_);
    const Eigen::MatrixXd A = Eigen::MatrixXd(P_.A), G = Eigen::MatrixXd(P_.Gr);
    K.block(0, n_, n_, p_) = A.transpose();
    K.block(n_, 0, p_, n_) = A;
    K.block(n_, n_, p_, p_).diagonal().setConstant(-reg_);
    K.block(0, n_ + p_, n_, m_) = G.transpose();
    K.block(n_ + p_, 0, m_, n_) = G;
    // -W^2, block diagonal: columns W^2 e_i restricted to the block of row i.
    const ConeLayout& C = P_.cones;
    Eigen::VectorXd e = Eigen::VectorXd::Zero(m_), col;
    auto fill_block = [&](int row, int q) {
      for (int i = row; i < row + q; ++i) {
        e.setZero();
        e[i] = 1.0;
        apply_w2(C, W, e, col);
        K.block(n_ + p_ + row, n_ + p_ + i, q, 1) = -col.segment(row, q);
      }
    };
    for (int i = 0; i < C.num_nonneg; ++i) fill_block(i, 1);
    for (int j = 0; j < C.num_soc(); ++j) fill_block(C.soc_offsets[j], C.soc_dims[j]);
    if (!K.allFinite()) return false;
    lu_.compute(K);
    return true;
  }

  bool solve_once(const Eigen::VectorXd& rx, const Eigen::VectorXd& ry, const VecIn& rz, Eigen::VectorXd& dx,
                  Eigen::VectorXd& dy, VecOut dz) override {
    Eigen::VectorXd r(n_ + p_ + m_);
    r << rx, ry, rz;
    const Eigen::VectorXd d = lu_.solve(r);
    dx = d.head(n_);
    dy = d.segment(n_, p_);
    dz = d.tail(m_);
    return d.allFinite();
  }

 private:
  double reg_;
  int n_ = 0, p_ = 0, m_ = 0;
  Eigen::PartialPivLU<Eigen::MatrixXd> lu_;
};

}  // namespace

std::unique_ptr<KktBackend> make_dense_backend(const ScaledProblem& P, double regularization) {
  return std::make_unique<DenseKktBackend>(P, regularization);
}

}  // namespace scantwin::socp
