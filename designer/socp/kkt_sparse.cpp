// Full sparse KKT backend on CHOLMOD (see kkt.h): the general problems' path. The quasidefinite
// matrix, in the order x (n), y (p), z (m), then two extra rows per large cone,
//
//   [ dI   A'   G'          ]
//   [ A   -dI   0           ]
//   [ G    0   -W^2 - dI    ]      small cones: -W_k^2 as a dense q x q block
//
// and for a large cone (dimension > kKktExpandAbove) the ECOS expansion (Domahidi et al. 2013, sec. 5.2)
// of W_k^2 = eta^2 (D + u u' - v v'), D = diag(d1, 1, ..., 1), v = (0, v1 q), u = (u0, u1 q):
//
//   [ -eta^2 D - dI   -eta^2 v   -eta^2 u ]   z rows of the cone
//   [ -eta^2 v'       -eta^2      0       ]   extra row 1
//   [ -eta^2 u'        0         +eta^2   ]   extra row 2
//
// whose Schur complement onto the z rows is -eta^2 (D - v v' + u u') = -W_k^2 (cones.h: W^2 =
// eta^2 (2 wbar wbar' - J)). So the matrix has O(q) entries per cone instead of q^2, and no column of
// G is coupled to another through a cone (the normal equations' H = G' W^{-2} G is dense on the columns
// a cone touches, and its conditioning is that of W^{-2} squared into the data).
//
// Factored by LDL' without pivoting in the fill-reducing order of SuiteSparse's AMD, computed once: the
// matrix is stored permuted (upper triangle of P K P'), so that a factorization is one copy of the
// values and LDL's up-looking pass; symbolic factorization and triangular solves by SuiteSparse's LDL,
// the numeric pass LDL's with ECOS's dynamic regularization (numeric()); ECOS's KKT solver is the same
// LDL + AMD. CHOLMOD's simplicial LDL' (tried first) does the same arithmetic but transposes the matrix
// into its order on every factorization: 30-90% more CPU on the CBLIB instances (chainsing_1000_1
// 0.185 s against 0.075 s), and 15-30% more even given the matrix pre-permuted.
// Regularization: static d on the diagonal (+d on x, -d on y and z), and dynamic, ECOS's: a pivot not
// of the quasidefinite sign (+ for x and the expansion's second row, - for the rest) or tiny is set to
// +-kDynamicPivot during the factorization, or, of the wrong sign, flipped (regularized_pivot()). Neither is exact:
// KktSystem refines every solve against the unregularized, unexpanded K (kkt.h), which is what makes
// the solutions accurate.
#include <algorithm>
#include <cmath>
#include <memory>
#include <stdexcept>
#include <vector>

extern "C" {
#include <amd.h>
#include <ldl.h>
}

#include "designer/socp/kkt.h"

namespace scantwin::socp {

namespace {

using Index = SuiteSparse_long;

// Dynamic regularization (numeric()): a pivot of the wrong sign or below kTinyPivot in magnitude is
// replaced by kDynamicPivot with the right sign (ECOS: 1e-13 and 7e-8). Measured on nql30, sched, nb,
// qssp30 with static regularization 1e-9 .. 1e-7 and this 1e-11 .. 2e-7: 1e-8 static (Settings::
// kkt_static_regularization) with 1e-7 here solved nql30 in the fewest iterations (20; 1e-9 static:
// "inaccurate" or numerical error, the x block of its 1,800 free variables is the regularization only).
constexpr double kTinyPivot = 1e-13;
constexpr double kDynamicPivot = 1e-7;

class SparseKktBackend final : public KktBackend {
 public:
  SparseKktBackend(const ScaledProblem& P, double reg)
      : KktBackend(P), reg_(reg), n_(static_cast<int>(P.c.size())), p_(static_cast<int>(P.b.size())),
        m_(P.cones.num_rows) {
    const ConeLayout& C = P.cones;
    for (int j = 0; j < C.num_soc(); ++j)
      if (C.soc_dims[j] > kKktExpandAbove) large_.push_back(j);
    N_ = n_ + p_ + m_ + 2 * static_cast<int>(large_.size());
    build_matrix();
    order_and_analyse();
    b_.resize(N_);
    x_.resize(N_);
  }

  int dense_tail_columns() const override { return N_ - static_cast<int>(s_); }

  bool do_factor(const NtScaling& W, const VecIn* /*rz_next: no reduction to take*/) override {
    fill_cones(W);
    for (double v : Kx_)
      if (!std::isfinite(v)) return false;
    set_regularization();
    for (size_t t = 0; t < Kx_.size(); ++t) PKx_[map_[t]] = Kx_[t];
    return numeric();
  }

  bool solve_once(const Eigen::VectorXd& rx, const Eigen::VectorXd& ry, const VecIn& rz, Eigen::VectorXd& dx,
                  Eigen::VectorXd& dy, VecOut dz) override {
    if (W_ == nullptr) throw std::logic_error("SparseKktBackend::solve_once before factor");
    // b in K's order, then into P K P''s: b_[k] = r[perm_[k]] (the expansion's rows are 0).
    std::copy(rx.data(), rx.data() + n_, x_.data());
    std::copy(ry.data(), ry.data() + p_, x_.data() + n_);
    std::copy(rz.data(), rz.data() + m_, x_.data() + n_ + p_);
    std::fill(x_.begin() + n_ + p_ + m_, x_.end(), 0.0);
    for (int k = 0; k < N_; ++k) b_[k] = x_[perm_[k]];
    ldl_l_lsolve(N_, b_.data(), Lp_.data(), Li_.data(), Lx_.data());
    ldl_l_dsolve(N_, b_.data(), D_.data());
    ldl_l_ltsolve(N_, b_.data(), Lp_.data(), Li_.data(), Lx_.data());
    for (int k = 0; k < N_; ++k) x_[perm_[k]] = b_[k];
    dx = Eigen::Map<const Eigen::VectorXd>(x_.data(), n_);
    dy = Eigen::Map<const Eigen::VectorXd>(x_.data() + n_, p_);
    dz = Eigen::Map<const Eigen::VectorXd>(x_.data() + n_ + p_, m_);
    return dx.allFinite() && dy.allFinite() && dz.allFinite();
  }

 private:
  // The cone part of K (upper triangle, K's order) from W; the diagonals without regularization.
  void fill_cones(const NtScaling& W) {
    const ConeLayout& C = P_.cones;
    double* v = Kx_.data();
    const Index* Kp = Kp_.data();
    const int z0 = n_ + p_;
    auto diag = [&](int col) -> double& { return v[Kp[col + 1] - 1]; };
    for (int i = 0; i < C.num_nonneg; ++i) {
      const double w = W.orth_w[i];
      diag(z0 + i) = -w * w;
    }
    size_t e = 0;  // next large cone
    for (int j = 0; j < C.num_soc(); ++j) {
      const int q = C.soc_dims[j], r0 = C.soc_offsets[j];
      const double* wb = W.wbar.data() + (r0 - C.num_nonneg);
      const double eta2 = W.eta[j] * W.eta[j];
      if (e < large_.size() && large_[e] == j) {
        // W^2 / eta^2 = 2 wbar wbar' - J = I + u u' - v v' with u = sqrt2 (||q||, a qh), v = sqrt2 (0, qh),
        // qh = q / ||q|| (header). D = I: ECOS's D = diag(d1, 1, ..) has d1 = 1 / (2 (2 a^2 - 1)), a
        // pivot of eta^2 / (4 a^2) whose elimination before the second extra row grows that row's
        // pivot by a^4 (measured: 1e-8 not reached on a 40-dim cone active at the optimum); with D = I
        // the growth is a^2, as in the dense block.
        const double a = wb[0];
        double w = 0.0;
        for (int i = 1; i < q; ++i) w += wb[i] * wb[i];
        const double nq = std::sqrt(w), inv_nq = nq > 0.0 ? 1.0 / nq : 0.0;
        for (int i = 0; i < q; ++i) diag(z0 + r0 + i) = -eta2;
        const int e1 = n_ + p_ + m_ + 2 * static_cast<int>(e);
        double* c1 = v + Kp[e1];  // rows r0+1 .. r0+q-1, then the diagonal
        double* c2 = v + Kp[e1 + 1];  // rows r0 .. r0+q-1, then the diagonal
        const double s2 = std::sqrt(2.0) * eta2;
        for (int i = 1; i < q; ++i) {
          // qh_i; for q = 0 (a = 1, W = eta I) any unit vector: e_1 (then u u' - v v' = 2 (a^2 - 1) e_1 e_1' = 0).
          const double qh = nq > 0.0 ? wb[i] * inv_nq : (i == 1 ? 1.0 : 0.0);
          c1[i - 1] = -s2 * qh;
          c2[i] = -s2 * a * qh;
        }
        c1[q - 1] = -eta2;
        c2[0] = -s2 * nq;
        c2[q] = eta2;
        ++e;
        continue;
      }
      // -W^2 = -eta^2 (2 wbar wbar' - J), upper triangle: column r0 + b holds rows r0 .. r0 + b last.
      for (int b = 0; b < q; ++b) {
        double* col = v + Kp[z0 + r0 + b + 1] - (b + 1);
        for (int a = 0; a <= b; ++a) col[a] = -eta2 * 2.0 * wb[a] * wb[b];
        col[b] += b == 0 ? eta2 : -eta2;
      }
    }
  }

  // The static regularization on the diagonal: +d on x, -d on y and z (not on the expansion's rows,
  // whose pivots are eta^2 in size). The x and y diagonals hold nothing else; the z diagonals hold
  // -W^2's (fill_cones).
  void set_regularization() {
    const Index* Kp = Kp_.data();
    for (int j = 0; j < n_; ++j) Kx_[Kp[j + 1] - 1] = reg_;
    for (int i = 0; i < p_; ++i) Kx_[Kp[n_ + i + 1] - 1] = -reg_;
    const int z0 = n_ + p_;
    for (int r = 0; r < m_; ++r)
      Kx_[Kp[z0 + r + 1] - 1] -= reg_;
  }

  // LDL' of P K P' (upper triangle PK*): the up-looking algorithm of SuiteSparse's ldl_l_numeric
  // (Davis, "Algorithm 849: A concise sparse Cholesky factorization package", 2005), line for line,
  // with ECOS's dynamic regularization added where LDL stops at a zero pivot: a pivot D(k) whose
  // sign is not the quasidefinite one (sign_) or whose magnitude is below kTinyPivot is replaced by
  // sign_(k) kDynamicPivot (ECOS's ldl.c does the same). LDL itself cannot do this (it has no
  // pivot hook and returns at the first zero pivot), so this one function is ours; the ordering (AMD),
  // the symbolic factorization and the triangular solves are SuiteSparse's.
  bool numeric() {
    const Index* Ap = PKp_.data();
    const Index* Ai = PKi_.data();
    const double* Ax = PKx_.data();
    const Index* Lp = Lp_.data();
    const Index* parent = parent_.data();
    Index* Lnz = lnz_.data();
    Index* Li = Li_.data();
    double* Lx = Lx_.data();
    double* D = D_.data();
    double* Y = Y_.data();
    Index* pattern = pattern_.data();
    Index* flag = flag_.data();
    dynamic_hits_ = 0;
    for (Index k = 0; k < s_; ++k) {
      Y[k] = 0.0;
      Index top = N_;
      flag[k] = k;
      Lnz[k] = 0;
      for (Index p = Ap[k]; p < Ap[k + 1]; ++p) {
        Index i = Ai[p];
        if (i > k) continue;
        Y[i] += Ax[p];
        Index len = 0;
        for (; flag[i] != k; i = parent[i]) {
          pattern[len++] = i;
          flag[i] = k;
        }
        while (len > 0) pattern[--top] = pattern[--len];
      }
      double dk = Y[k];
      Y[k] = 0.0;
      for (; top < N_; ++top) {
        const Index i = pattern[top];
        const double yi = Y[i];
        Y[i] = 0.0;
        const Index p2 = Lp[i] + Lnz[i];
        Index p = Lp[i];
        for (; p < p2; ++p) Y[Li[p]] -= Lx[p] * yi;
        const double lki = yi / D[i];
        dk -= lki * yi;
        Li[p] = k;
        Lx[p] = lki;
        ++Lnz[i];
      }
      if (!std::isfinite(dk)) return false;
      D[k] = regularized_pivot(k, dk);
    }
    return s_ == N_ || numeric_dense_tail();
  }

  // Dynamic regularization of pivot k (numeric()), ECOS's with one change: a pivot of the wrong sign
  // keeps its magnitude (sign_(k) max(|dk|, kDynamicPivot)). In exact arithmetic every pivot of the
  // quasidefinite matrix has its sign; one that comes out wrong is rounding noise of about its own
  // size, from the cancellation of huge Schur complement entries. ECOS's +-kDynamicPivot in its place
  // makes every later pivot that meets it grow by |l|^2 / kDynamicPivot: sched_50_50_orig, iteration
  // 29, two y pivots at +0.0039 and +1.4e4 replaced by -1e-7 grew the last pivot to 1.6e19, the
  // refined solve's residual was 1.6e5 and the step stalled (8e-8 off the optimum; with the magnitude
  // kept: 4 more iterations to 1.5e-9 relative gap). Refinement against the unregularized system
  // corrects either choice where the factor is a usable preconditioner.
  double regularized_pivot(Index k, double dk) {
    if (sign_[k] == 0.0) {  // an expansion row: no sign known in advance, only tiny pivots replaced
      if (std::abs(dk) < kTinyPivot) {
        dk = dk < 0.0 ? -kDynamicPivot : kDynamicPivot;
        ++dynamic_hits_;
      }
    } else if (!(sign_[k] * dk > kTinyPivot)) {
      dk = sign_[k] * std::max(std::abs(dk), kDynamicPivot);
      ++dynamic_hits_;
    }
    return dk;
  }

  // The rows k >= s_ of L when L's trailing t = N - s_ columns are dense (order_and_analyse): with
  // P K P' = [K11 K12; K21 K22], L11 D1 L11' = K11 (numeric()'s up-looking rows), each row of
  // L21 = K21 L11^-T D1^-1 by a sparse solve with L11 alone, the Schur complement
  // S = K22 - L21 D1 L21' as one dense product (Eigen's GEMM), and S = L22 D2 L22' dense. The up-looking
  // pass does the same sums one row at a time through the sparse columns of L: on nb (123 dense
  // equality rows, every x column meets all of them) that was 65% of the solve's CPU time.
  // L21 and L22 go into LDL's column storage as the up-looking pass would put them, so the solves are
  // LDL's as before.
  bool numeric_dense_tail() {
    const Index t = N_ - s_;
    std::copy(lnz_.begin(), lnz_.begin() + s_, lnz11_.begin());  // the L11 part of each column i < s_
    L21_.setZero();
    S_.setZero();
    for (Index k = s_; k < N_; ++k) {
      Index top = N_;
      flag_[k] = k;
      for (Index p = PKp_[k]; p < PKp_[k + 1]; ++p) {
        Index i = PKi_[p];
        if (i > k) continue;
        if (i >= s_) {
          S_(k - s_, i - s_) += PKx_[p];  // K22, lower triangle
          continue;
        }
        Y_[i] += PKx_[p];
        Index len = 0;
        for (; i < s_ && flag_[i] != k; i = parent_[i]) {
          pattern_[len++] = i;
          flag_[i] = k;
        }
        while (len > 0) pattern_[--top] = pattern_[--len];
      }
      for (; top < N_; ++top) {
        const Index i = pattern_[top];
        const double yi = Y_[i];
        Y_[i] = 0.0;
        const Index p2 = Lp_[i] + lnz11_[i];
        for (Index p = Lp_[i]; p < p2; ++p) Y_[Li_[p]] -= Lx_[p] * yi;
        const double lki = yi / D_[i];
        const Index pos = Lp_[i] + lnz_[i];
        Li_[pos] = k;
        Lx_[pos] = lki;
        ++lnz_[i];
        L21_(k - s_, tail_col_[i]) = lki;
      }
    }
    for (Index c = 0; c < static_cast<Index>(tail_cols_.size()); ++c) D1c_[c] = D_[tail_cols_[c]];
    Y21_.noalias() = L21_ * D1c_.asDiagonal();
    S_.triangularView<Eigen::Lower>() -= Y21_ * L21_.transpose();
    // Dense LDL' of S (lower triangle), right-looking, with the same dynamic regularization.
    for (Index j = 0; j < t; ++j) {
      double dj = S_(j, j);
      if (!std::isfinite(dj)) return false;
      dj = regularized_pivot(s_ + j, dj);
      D_[s_ + j] = dj;
      const Index r = t - j - 1;
      if (r == 0) continue;
      auto v = S_.col(j).tail(r);
      // S(j+1:, j+1:) -= v v' / dj (lower part, column by column), then L(:, j) = v / dj.
      for (Index c = 0; c < r; ++c) S_.col(j + 1 + c).tail(r - c) -= (v(c) / dj) * v.tail(r - c);
      v /= dj;
      const Index col = s_ + j;
      Index pos = Lp_[col];
      for (Index i = 0; i < r; ++i, ++pos) {
        Li_[pos] = col + 1 + i;
        Lx_[pos] = v(i);
      }
      lnz_[col] = r;
    }
    lnz_[N_ - 1] = 0;
    return true;
  }

  // K's pattern (upper triangle, column by column, rows ascending) and its constant values (A, G).
  void build_matrix() {
    const ConeLayout& C = P_.cones;
    const Eigen::SparseMatrix<double, Eigen::RowMajor> Ar = P_.A;  // A's rows are the y columns
    const auto& Gr = P_.Gr;
    Kp_.assign(N_ + 1, 0);
    std::vector<int> cone_of_row(m_, -1), large_index(C.num_soc(), -1);
    for (size_t e = 0; e < large_.size(); ++e) large_index[large_[e]] = static_cast<int>(e);
    for (int j = 0; j < C.num_soc(); ++j)
      for (int i = 0; i < C.soc_dims[j]; ++i) cone_of_row[C.soc_offsets[j] + i] = j;
    expanded_row_.assign(m_, 0);
    for (int j : large_)
      for (int i = 0; i < C.soc_dims[j]; ++i) expanded_row_[C.soc_offsets[j] + i] = 1;
    for (int j = 0; j < n_; ++j) Kp_[j + 1] = 1;
    for (int i = 0; i < p_; ++i) Kp_[n_ + i + 1] = Ar.outerIndexPtr()[i + 1] - Ar.outerIndexPtr()[i] + 1;
    for (int r = 0; r < m_; ++r) {
      const int j = cone_of_row[r];
      const int above = (j < 0 || large_index[j] >= 0) ? 0 : r - C.soc_offsets[j];
      Kp_[n_ + p_ + r + 1] = Gr.outerIndexPtr()[r + 1] - Gr.outerIndexPtr()[r] + above + 1;
    }
    for (size_t e = 0; e < large_.size(); ++e) {
      const int q = C.soc_dims[large_[e]];
      Kp_[n_ + p_ + m_ + 2 * e + 1] = q;      // rows 1 .. q-1 of the cone + diagonal
      Kp_[n_ + p_ + m_ + 2 * e + 2] = q + 1;  // rows 0 .. q-1 + diagonal
    }
    for (int k = 0; k < N_; ++k) Kp_[k + 1] += Kp_[k];
    Ki_.assign(Kp_[N_], 0);
    Kx_.assign(Kp_[N_], 0.0);
    sign_k_.assign(N_, -1.0);
    for (int j = 0; j < n_; ++j) {
      Ki_[Kp_[j]] = j;
      sign_k_[j] = 1.0;
    }
    for (int i = 0; i < p_; ++i) {
      Index t = Kp_[n_ + i];
      for (auto k = Ar.outerIndexPtr()[i]; k < Ar.outerIndexPtr()[i + 1]; ++k, ++t) {
        Ki_[t] = Ar.innerIndexPtr()[k];
        Kx_[t] = Ar.valuePtr()[k];
      }
      Ki_[t] = n_ + i;
    }
    const int z0 = n_ + p_;
    for (int r = 0; r < m_; ++r) {
      Index t = Kp_[z0 + r];
      for (auto k = Gr.outerIndexPtr()[r]; k < Gr.outerIndexPtr()[r + 1]; ++k, ++t) {
        Ki_[t] = Gr.innerIndexPtr()[k];
        Kx_[t] = Gr.valuePtr()[k];
      }
      const int j = cone_of_row[r];
      if (j >= 0 && large_index[j] < 0)
        for (int r1 = C.soc_offsets[j]; r1 < r; ++r1) Ki_[t++] = z0 + r1;
      Ki_[t] = z0 + r;
    }
    for (size_t e = 0; e < large_.size(); ++e) {
      const int q = C.soc_dims[large_[e]], r0 = C.soc_offsets[large_[e]];
      const int e1 = n_ + p_ + m_ + 2 * static_cast<int>(e);
      Index t = Kp_[e1];
      for (int i = 1; i < q; ++i) Ki_[t++] = z0 + r0 + i;
      Ki_[t] = e1;
      t = Kp_[e1 + 1];
      for (int i = 0; i < q; ++i) Ki_[t++] = z0 + r0 + i;
      Ki_[t] = e1 + 1;
      sign_k_[e1] = sign_k_[e1 + 1] = 0.0;
    }
  }

  // AMD order of K, the permuted upper triangle P K P' (map_: K's entry t -> its position there) and
  // LDL's symbolic factorization of it.
  void order_and_analyse() {
    perm_.resize(N_);
    double control[AMD_CONTROL], info[AMD_INFO];
    amd_l_defaults(control);
    const Index st = amd_l_order(N_, Kp_.data(), Ki_.data(), perm_.data(), control, info);
    if (st != AMD_OK && st != AMD_OK_BUT_JUMBLED) throw std::runtime_error("AMD: ordering of the KKT matrix failed");
    std::vector<Index> pinv(N_);
    for (int k = 0; k < N_; ++k) pinv[perm_[k]] = k;
    sign_.resize(N_);
    for (int k = 0; k < N_; ++k) sign_[k] = sign_k_[perm_[k]];
    const Index nnz = Kp_[N_];
    PKp_.assign(N_ + 1, 0);
    for (int j = 0; j < N_; ++j)
      for (Index t = Kp_[j]; t < Kp_[j + 1]; ++t) ++PKp_[std::max(pinv[Ki_[t]], pinv[j]) + 1];
    for (int k = 0; k < N_; ++k) PKp_[k + 1] += PKp_[k];
    PKi_.resize(nnz);
    PKx_.assign(nnz, 0.0);
    map_.resize(nnz);
    std::vector<Index> next(PKp_.begin(), PKp_.end() - 1);
    for (int j = 0; j < N_; ++j)
      for (Index t = Kp_[j]; t < Kp_[j + 1]; ++t) {
        const Index a = pinv[Ki_[t]], b = pinv[j];
        const Index pos = next[std::max(a, b)]++;
        PKi_[pos] = std::min(a, b);
        map_[t] = pos;
      }
    Lp_.resize(N_ + 1);
    parent_.resize(N_);
    lnz_.resize(N_);
    flag_.resize(N_);
    ldl_l_symbolic(N_, PKp_.data(), PKi_.data(), Lp_.data(), parent_.data(), lnz_.data(), flag_.data(), nullptr,
                   nullptr);
    Li_.resize(std::max<Index>(1, Lp_[N_]));
    Lx_.resize(std::max<Index>(1, Lp_[N_]));
    D_.resize(N_);
    Y_.resize(N_);
    pattern_.resize(N_);
    find_dense_tail();
  }

  // The dense trailing columns of L (numeric_dense_tail): the largest t with column k of L full below
  // the diagonal for every k >= N - t, used from kDenseTailMin columns on (below that the dense
  // product gains nothing). tail_cols_: the columns i < s_ with entries in rows >= s_ (those of L21),
  // found by the etree reach of the trailing rows, as numeric_dense_tail walks it.
  void find_dense_tail() {
    Index t = 0;
    while (t < N_ && lnz_[N_ - 1 - t] == t) ++t;
    s_ = t >= kDenseTailMin ? N_ - t : N_;
    if (s_ == N_) return;
    tail_col_.assign(s_, 0);  // first: the entries of column i in rows >= s_
    tail_cols_.clear();
    std::vector<Index> flag(N_, -1);
    for (Index k = s_; k < N_; ++k) {
      flag[k] = k;
      for (Index p = PKp_[k]; p < PKp_[k + 1]; ++p)
        for (Index i = PKi_[p]; i < s_ && flag[i] != k; i = parent_[i]) {
          flag[i] = k;
          ++tail_col_[i];
        }
    }
    // The dense product costs t^2 |C| / 2 multiply-adds for the lower triangle (|C| = tail_cols_), the
    // sparse pass about sum c_i^2 / 2 (c_i: column i's entries in the tail) at several times the cost
    // per operation (indirect addressing): dense where it does at most twice the operations. nb: every
    // x column meets all 123 dense rows (c_i = t); nql30, qssp30: a few columns do (dense 1.6x slower).
    const double tt = static_cast<double>(N_ - s_);
    double sparse_ops = 0.0, cols = 0.0;
    for (Index i = 0; i < s_; ++i)
      if (tail_col_[i] > 0) {
        sparse_ops += static_cast<double>(tail_col_[i]) * static_cast<double>(tail_col_[i]);
        cols += 1.0;
      }
    if (tt * tt * cols > 2.0 * sparse_ops) {
      s_ = N_;
      return;
    }
    for (Index i = 0; i < s_; ++i)
      if (tail_col_[i] > 0) {
        tail_col_[i] = static_cast<Index>(tail_cols_.size());
        tail_cols_.push_back(i);
      } else {
        tail_col_[i] = -1;
      }
    lnz11_.resize(s_);
    L21_.resize(N_ - s_, static_cast<Eigen::Index>(tail_cols_.size()));
    Y21_.resizeLike(L21_);
    D1c_.resize(static_cast<Eigen::Index>(tail_cols_.size()));
    S_.resize(N_ - s_, N_ - s_);
  }

  static constexpr Index kDenseTailMin = 32;
  Index s_ = 0;  // first dense trailing column of L (N_ if none is used)
  std::vector<Index> tail_col_, tail_cols_, lnz11_;
  Eigen::MatrixXd L21_, Y21_, S_;
  Eigen::VectorXd D1c_;
  double reg_;
  int dynamic_hits_ = 0;  // pivots replaced in the last factorization
  int n_ = 0, p_ = 0, m_ = 0, N_ = 0;
  std::vector<int> large_;  // the expanded cones, ascending
  std::vector<char> expanded_row_;  // per cone row: in an expanded cone
  std::vector<Index> Kp_, Ki_;  // K, upper triangle, K's order
  std::vector<double> Kx_;
  std::vector<double> sign_k_, sign_;  // the pivots' quasidefinite signs in K's order and in P K P''s
  std::vector<Index> perm_, PKp_, PKi_, map_;
  std::vector<double> PKx_;
  std::vector<Index> Lp_, parent_, lnz_, flag_, Li_, pattern_;
  std::vector<double> Lx_, D_, Y_, b_, x_;
};

}  // namespace

std::unique_ptr<KktBackend> make_sparse_kkt_backend(const ScaledProblem& P, double regularization) {
  return std::make_unique<SparseKktBackend>(P, regularization);
}

}  // namespace scantwin::socp
