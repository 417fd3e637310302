// Normal-equation KKT backend on CHOLMOD (see kkt.h). Per iteration: O(sum_k q_k |S_k|^2) assembly of
// H = sum_k (W_k^{-1} G_k)'(W_k^{-1} G_k) from small per-cone dense blocks (S_k = columns cone k touches),
// then one numeric LDL' factorization of the (n + p) x (n + p) quasidefinite matrix.
#include <algorithm>
#include <cmath>
#include <memory>
#include <stdexcept>
#include <vector>

#include "designer/socp/cholmod_handle.h"
#include "designer/socp/kkt.h"

namespace scantwin::socp {

namespace {

struct Block {
  int soc;        // -1 for an orthant row
  int row;        // first row in G
  int q;          // rows
  int col_begin;  // into cols
  int ncols;
  int gval_begin;  // into gvals, q x ncols column-major
  int pos_begin;   // into pos, ncols (ncols + 1) / 2 entries, pairs (a <= b) ordered by b then a
};

class CholmodNormalBackend final : public KktBackend {
 public:
  CholmodNormalBackend(const ScaledProblem& P, double reg) : P_(P), reg_(reg) {
    n_ = static_cast<int>(P.c.size());
    p_ = static_cast<int>(P.b.size());
    build_blocks();
    build_pattern();
    cholmod_common* c = common_.get();
    c->supernodal = CHOLMOD_SIMPLICIAL;
    c->final_ll = 0;  // LDL' (quasidefinite: +d on the x block, -d on the y block)
    c->print = 0;
    c->error_handler = nullptr;
  }

  bool factor(const NtScaling& W) override {
    std::fill(vals_.begin(), vals_.end(), 0.0);
    for (int j = 0; j < n_; ++j) vals_[diag_pos_[j]] += reg_;
    for (int k = 0; k < p_; ++k) vals_[diag_pos_[n_ + k]] -= reg_;
    for (size_t t = 0; t < a_pos_.size(); ++t) vals_[a_pos_[t]] += a_val_[t];
    for (const Block& B : blocks_) {
      // M = W_k^{-1} G_k; its Gram matrix M'M = G_k' W_k^{-2} G_k is this cone's block of H.
      double* M = work_.data();
      std::copy(gvals_.begin() + B.gval_begin, gvals_.begin() + B.gval_begin + B.q * B.ncols, M);
      for (int a = 0; a < B.ncols; ++a) apply_winv_block(P_.cones, W, B.soc, B.row, M + a * B.q);
      int t = B.pos_begin;
      for (int b = 0; b < B.ncols; ++b) {
        const double* mb = M + b * B.q;
        for (int a = 0; a <= b; ++a) {
          const double* ma = M + a * B.q;
          double d = 0.0;
          for (int i = 0; i < B.q; ++i) d += ma[i] * mb[i];
          vals_[pos_[t++]] += d;
        }
      }
    }
    for (double v : vals_)
      if (!std::isfinite(v)) return false;
    W_ = &W;
    cholmod_common* c = common_.get();
    std::copy(vals_.begin(), vals_.end(), static_cast<double*>(K_->x));
    if (!L_) {
      L_.reset(cholmod_l_analyze(K_.get(), c));
      if (!L_) return false;
    }
    const int ok = cholmod_l_factorize(K_.get(), L_.get(), c);
    if (!ok || c->status < CHOLMOD_OK) return false;
    if (L_->minor < L_->n) return false;
    // LDL' diagonal check: every pivot finite and nonzero.
    const auto* Lp = static_cast<const SuiteSparse_long*>(L_->p);
    const auto* Lx = static_cast<const double*>(L_->x);
    for (size_t j = 0; j < L_->n; ++j) {
      const double d = Lx[Lp[j]];
      if (!std::isfinite(d) || d == 0.0) return false;
    }
    return true;
  }

  bool solve_once(const Eigen::VectorXd& rx, const Eigen::VectorXd& ry, const Eigen::VectorXd& rz,
                  Eigen::VectorXd& dx, Eigen::VectorXd& dy, Eigen::VectorXd& dz) override {
    if (W_ == nullptr) throw std::logic_error("CholmodNormalBackend::solve_once before factor");
    cholmod_common* c = common_.get();
    apply_winv2(P_.cones, *W_, rz, tmp_);
    if (!B_) {  // right-hand side buffer, allocated once
      B_.reset(cholmod_l_allocate_dense(n_ + p_, 1, n_ + p_, CHOLMOD_REAL, c));
      if (!B_) return false;
    }
    double* bx = static_cast<double*>(B_->x);
    Eigen::Map<Eigen::VectorXd> bmap(bx, n_);
    bmap = rx;
    bmap.noalias() += P_.G.transpose() * tmp_;
    if (p_ > 0) Eigen::Map<Eigen::VectorXd>(bx + n_, p_) = ry;
    std::unique_ptr<cholmod_dense, CholmodDenseDeleter> X(cholmod_l_solve(CHOLMOD_A, L_.get(), B_.get(), c),
                                                          CholmodDenseDeleter{c});
    if (!X) return false;
    const double* xx = static_cast<const double*>(X->x);
    dx = Eigen::Map<const Eigen::VectorXd>(xx, n_);
    dy = Eigen::Map<const Eigen::VectorXd>(xx + n_, p_);
    // dz = W^{-2} (G dx - rz): subtract first (G dx ~ rz on active cones), then scale.
    multiply_g(P_, dx, gdx_);
    apply_winv2_diff(P_.cones, *W_, gdx_, rz, dz);  // one fused pass
    return dx.allFinite() && dy.allFinite() && dz.allFinite();
  }

 private:
  void build_blocks() {
    const ConeLayout& K = P_.cones;
    Eigen::SparseMatrix<double, Eigen::RowMajor> Gr(P_.G);
    Gr.makeCompressed();
    auto add_block = [&](int soc, int row, int q) {
      Block B{soc, row, q, static_cast<int>(cols_.size()), 0, static_cast<int>(gvals_.size()),
              static_cast<int>(pos_count_)};
      std::vector<int> cs;
      for (int i = row; i < row + q; ++i)
        for (Eigen::SparseMatrix<double, Eigen::RowMajor>::InnerIterator e(Gr, i); e; ++e)
          cs.push_back(static_cast<int>(e.col()));
      std::sort(cs.begin(), cs.end());
      cs.erase(std::unique(cs.begin(), cs.end()), cs.end());
      B.ncols = static_cast<int>(cs.size());
      cols_.insert(cols_.end(), cs.begin(), cs.end());
      gvals_.resize(gvals_.size() + static_cast<size_t>(q) * cs.size(), 0.0);
      for (int i = row; i < row + q; ++i)
        for (Eigen::SparseMatrix<double, Eigen::RowMajor>::InnerIterator e(Gr, i); e; ++e) {
          const int a = static_cast<int>(std::lower_bound(cs.begin(), cs.end(), e.col()) - cs.begin());
          gvals_[B.gval_begin + a * q + (i - row)] += e.value();
        }
      pos_count_ += static_cast<size_t>(B.ncols) * (B.ncols + 1) / 2;
      if (B.ncols > 0) blocks_.push_back(B);
    };
    for (int i = 0; i < K.num_nonneg; ++i) add_block(-1, i, 1);
    for (int j = 0; j < K.num_soc(); ++j) add_block(j, K.soc_offsets[j], K.soc_dims[j]);
    size_t most = 0;
    for (const Block& B : blocks_) most = std::max(most, static_cast<size_t>(B.q) * B.ncols);
    work_.resize(most);
  }

  void build_pattern() {
    const int N = n_ + p_;
    std::vector<std::pair<int, int>> entries;  // (col, row), row <= col
    for (int j = 0; j < N; ++j) entries.emplace_back(j, j);
    for (const Block& B : blocks_)
      for (int b = 0; b < B.ncols; ++b)
        for (int a = 0; a <= b; ++a) entries.emplace_back(cols_[B.col_begin + b], cols_[B.col_begin + a]);
    // A' block: column n + k, rows = columns of A in row k.
    for (int i = 0; i < n_; ++i)
      for (Eigen::SparseMatrix<double>::InnerIterator e(P_.A, i); e; ++e)
        entries.emplace_back(n_ + static_cast<int>(e.row()), i);
    std::sort(entries.begin(), entries.end());
    entries.erase(std::unique(entries.begin(), entries.end()), entries.end());
    cholmod_common* c = common_.get();
    K_ = std::unique_ptr<cholmod_sparse, CholmodSparseDeleter>(
        cholmod_l_allocate_sparse(N, N, entries.size(), 1, 1, 1, CHOLMOD_REAL, c), CholmodSparseDeleter{c});
    if (!K_) throw std::runtime_error("CHOLMOD: cannot allocate the normal-equation matrix");
    auto* Kp = static_cast<SuiteSparse_long*>(K_->p);
    auto* Ki = static_cast<SuiteSparse_long*>(K_->i);
    std::vector<SuiteSparse_long> colptr(N + 1, 0);
    for (const auto& e : entries) ++colptr[e.first + 1];
    for (int j = 0; j < N; ++j) colptr[j + 1] += colptr[j];
    for (int j = 0; j <= N; ++j) Kp[j] = colptr[j];
    for (size_t t = 0; t < entries.size(); ++t) Ki[t] = entries[t].second;
    vals_.assign(entries.size(), 0.0);
    auto find = [&](int row, int col) -> int {
      const SuiteSparse_long* b = Ki + Kp[col];
      const SuiteSparse_long* e = Ki + Kp[col + 1];
      const SuiteSparse_long* it = std::lower_bound(b, e, static_cast<SuiteSparse_long>(row));
      if (it == e || *it != row) throw std::logic_error("normal-equation pattern lookup failed");
      return static_cast<int>(it - Ki);
    };
    diag_pos_.resize(N);
    for (int j = 0; j < N; ++j) diag_pos_[j] = find(j, j);
    pos_.resize(pos_count_);
    for (const Block& B : blocks_) {
      int t = B.pos_begin;
      for (int b = 0; b < B.ncols; ++b)
        for (int a = 0; a <= b; ++a) pos_[t++] = find(cols_[B.col_begin + a], cols_[B.col_begin + b]);
    }
    for (int i = 0; i < n_; ++i)
      for (Eigen::SparseMatrix<double>::InnerIterator e(P_.A, i); e; ++e) {
        a_pos_.push_back(find(i, n_ + static_cast<int>(e.row())));
        a_val_.push_back(e.value());
      }
  }

  const ScaledProblem& P_;
  double reg_;
  int n_ = 0, p_ = 0;
  std::vector<Block> blocks_;
  std::vector<int> cols_;
  std::vector<double> gvals_;
  size_t pos_count_ = 0;
  std::vector<int> pos_, diag_pos_, a_pos_;
  std::vector<double> a_val_, vals_;
  Eigen::VectorXd tmp_, gdx_;
  std::vector<double> work_;  // one block's W^{-1} G_k
  const NtScaling* W_ = nullptr;
  CholmodCommon common_;  // declared before the objects it frees (destroyed after them)
  std::unique_ptr<cholmod_sparse, CholmodSparseDeleter> K_{nullptr, CholmodSparseDeleter{nullptr}};
  std::unique_ptr<cholmod_factor, CholmodFactorDeleter> L_{nullptr, CholmodFactorDeleter{common_.get()}};
  std::unique_ptr<cholmod_dense, CholmodDenseDeleter> B_{nullptr, CholmodDenseDeleter{common_.get()}};
};

}  // namespace

std::unique_ptr<KktBackend> make_cholmod_backend(const ScaledProblem& P, double regularization) {
  return std::make_unique<CholmodNormalBackend>(P, regularization);
}

}  // namespace scantwin::socp
