// Normal-equation KKT backend on CHOLMOD (see kkt.h). Per iteration: O(sum_k q_k |S_k|^2) assembly of
// H = sum_k (W_k^{-1} G_k)'(W_k^{-1} G_k) from small per-cone dense blocks (S_k = columns cone k touches),
// then one numeric LDL' factorization of the (n + p) x (n + p) quasidefinite matrix. A right-hand side
// G' W^{-2} rz = sum_k M_k' (W_k^{-1} rz_k), M_k = W_k^{-1} G_k recomputed from G and W per pass (not
// stored: at N = 100,000 that would be 14 MB written per factorization and read per solve). Solves are
// two passes over the cone blocks (right-hand side; back-substitution dz = W^{-2}(G dx - rz)), and the
// unreduced residual used by refinement (kkt.h) is computed inside the back-substitution pass (G dz,
// W^2 dz per block, no extra pass over m).
#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <stdexcept>
#include <vector>

#include "designer/socp/cholmod_handle.h"
#include "designer/socp/cone_kernels.h"
#include "designer/socp/huge_alloc.h"
#include "designer/socp/kkt.h"
#include "designer/socp/target.h"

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
  bool fast;       // a 3-dim second-order cone touching exactly 2 columns (the CCP shape)
};

// A run of vector groups (4 contiguous fast blocks each, all on the same two columns c0, c1): group g
// covers rows row0 + 12 g .., cones soc0 + 4 g .., G values gval0 + 24 g .., and its entries of H are at
// positions p0, p1, p2 of (c0,c0), (c0,c1), (c1,c1). A run's blocks are not stored (no Block, columns
// or positions: the passes read nothing per block in a run; k0 = k1 there). ngroups = 0 marks the
// stored blocks [k0, k1) of blocks_ between runs, handled one by one.
struct Segment {
  int k0, k1, ngroups, row0, soc0, gval0, c0, c1, p0, p1, p2;
};

class CholmodNormalBackend final : public KktBackend {
 public:
  CholmodNormalBackend(const ScaledProblem& P, double reg) : KktBackend(P), reg_(reg) {
    n_ = static_cast<int>(P.c.size());
    p_ = static_cast<int>(P.b.size());
    build_blocks();
    build_pattern();
    for (const Segment& sg : segments_)
      if (sg.ngroups > 0) groups_.runs.push_back(DenseGroups::Run{sg.soc0, sg.ngroups, sg.gval0, sg.c0, sg.c1});
    groups_.values = gvals_.data();
    cholmod_common* c = common_.get();
    c->supernodal = CHOLMOD_SIMPLICIAL;
    c->final_ll = 0;  // LDL' (quasidefinite: +d on the x block, -d on the y block)
    c->print = 0;
    c->error_handler = nullptr;
    acc_.resize(n_);
  }

  SCANTWIN_SOCP_HOT
  bool do_factor(const NtScaling& W, const VecIn* rz_next) override {
    std::fill(vals_.begin(), vals_.end(), 0.0);
    for (int j = 0; j < n_; ++j) vals_[diag_pos_[j]] += reg_;
    for (int k = 0; k < p_; ++k) vals_[diag_pos_[n_ + k]] -= reg_;
    for (size_t t = 0; t < a_pos_.size(); ++t) vals_[a_pos_[t]] += a_val_[t];
    // Fast blocks: the three entries of their 2 x 2 block are summed in registers over runs of blocks on
    // the same columns (no store/reload of vals_ per block), 4 independent blocks per step.
    int r0 = -1, r1 = -1, r2 = -1;
    double h0 = 0.0, h1 = 0.0, h2 = 0.0;
    auto flush = [&]() {
      if (r0 >= 0) {
        vals_[r0] += h0;
        vals_[r1] += h1;
        vals_[r2] += h2;
      }
      r0 = -1;
      h0 = h1 = h2 = 0.0;
    };
    auto add_fast = [&](const Block& B, const double* M) {
      const int* p = pos_.data() + B.pos_begin;  // (0,0), (0,1), (1,1)
      if (p[0] != r0 || p[1] != r1 || p[2] != r2) {
        flush();
        r0 = p[0];
        r1 = p[1];
        r2 = p[2];
      }
      h0 += M[0] * M[0] + M[1] * M[1] + M[2] * M[2];
      h1 += M[0] * M[3] + M[1] * M[4] + M[2] * M[5];
      h2 += M[3] * M[3] + M[4] * M[4] + M[5] * M[5];
    };
    // sum_k M_k' W_k^{-1} h_k, the right-hand side part of the first solve after each factorization
    // (reduced_solve), taken here while M is in registers; segments in order as in reduced_solve.
    h_sum_.setZero(n_);
    Accumulator Ah{h_sum_};
    // The same for the next solve's rz (the predictor's right-hand side): that solve's reduction pass
    // (reduced_solve) is not needed then. Same operations and order as there (rhs_group4 computes M
    // the same way), so the sum has the same bits.
    next_rz_ = nullptr;
    const double* qz = rz_next && rz_next->size() == P_.h.size() ? rz_next->data() : nullptr;
    next_sum_.setZero(n_);
    Accumulator Aq{next_sum_};
    for (const Segment& sg : segments_) {
      if (sg.ngroups > 0) {  // runs of 4 contiguous fast blocks on the same columns, one vector lane each
        if (sg.p0 != r0 || sg.p1 != r1 || sg.p2 != r2) {
          flush();
          r0 = sg.p0;
          r1 = sg.p1;
          r2 = sg.p2;
        }
        switch_columns(sg, Ah);
        if (qz) switch_columns(sg, Aq);
        for (int g = 0; g < sg.ngroups; ++g) {
          double hb[3][4];
          kernels::Lane4 d0{}, d1{}, q0{}, q1{};
          factor_group4(W, sg, g, qz, hb, d0, d1, q0, q1);
          for (int c = 0; c < 4; ++c) {
            h0 += hb[0][c];
            h1 += hb[1][c];
            h2 += hb[2][c];
          }
          accumulate4(d0, d1, Ah);
          if (qz) accumulate4(q0, q1, Aq);
        }
        continue;
      }
      const size_t nb = static_cast<size_t>(sg.k1);
      for (size_t k = static_cast<size_t>(sg.k0); k < nb;) {
        if (k + 4 <= nb && fast_run_[k] >= 4) {
          const Block* Bs = blocks_.data() + k;
          double M[4][6];
          for (int c = 0; c < 4; ++c) fast_m(W, Bs[c], M[c]);
          for (int c = 0; c < 4; ++c) add_fast(Bs[c], M[c]);
          k += 4;
          continue;
        }
        const Block& B = blocks_[k++];
        if (B.fast) {
          double M[6];
          fast_m(W, B, M);
          add_fast(B, M);
        } else {
          factor_block<0, 0>(W, B);
        }
      }
      rhs_scalar_segment(W, sg, P_.h, Ah);
      if (qz) rhs_scalar_segment(W, sg, *rz_next, Aq);
    }
    Ah.flush();
    if (qz) {
      Aq.flush();
      next_rz_ = qz;
    }
    flush();
    for (double v : vals_)
      if (!std::isfinite(v)) return false;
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

  const DenseGroups* dense_groups() const override { return &groups_; }

  bool solve_once(const Eigen::VectorXd& rx, const Eigen::VectorXd& ry, const VecIn& rz, Eigen::VectorXd& dx,
                  Eigen::VectorXd& dy, VecOut dz) override {
    if (!reduced_solve(rx, ry, rz, dx, dy)) return false;
    back_substitute(dx, rz, nullptr, dz, nullptr);
    return dz_finite_;
  }

  bool solve_residual(const Eigen::VectorXd& rx, const Eigen::VectorXd& ry, const VecIn& rz, Eigen::VectorXd& dx,
                      Eigen::VectorXd& dy, VecOut dz, Eigen::VectorXd& ex, Eigen::VectorXd& ey, VecOut ez,
                      double& err, bool store_ez, double* rz_max) override {
    if (!reduced_solve(rx, ry, rz, dx, dy)) return false;
    const Target t{rx, ry, rz, dx, dy, ex, ey, ez, store_ez, rz_max};
    err = back_substitute(dx, rz, nullptr, dz, &t);
    return dz_finite_;
  }

  bool correct(const Eigen::VectorXd& rx, const Eigen::VectorXd& ry, const VecIn& rz, const Eigen::VectorXd& ex,
               const Eigen::VectorXd& ey, const VecIn& ez, const Eigen::VectorXd& dx, const Eigen::VectorXd& dy,
               const VecIn& dz, Eigen::VectorXd& nx, Eigen::VectorXd& ny, VecOut nz, Eigen::VectorXd& fx,
               Eigen::VectorXd& fy, VecOut fz, double& nerr) override {
    if (!reduced_solve(ex, ey, ez, cx_, cy_)) return false;
    nx = dx + cx_;
    ny = dy + cy_;
    // nz = dz + W^{-2}(G cx - ez) and the residual of (nx, ny, nz) in the same pass.
    const Target t{rx, ry, rz, nx, ny, fx, fy, fz, true, nullptr};
    nerr = back_substitute(cx_, ez, &dz, nz, &t);
    return dz_finite_;  // nz finite (KktBackend::correct)
  }

 private:
  // Residual target of a back-substitution pass: e = r - K (x, y, dz) for the dz being computed.
  struct Target {
    const Eigen::VectorXd& rx;
    const Eigen::VectorXd& ry;
    const VecIn& rz;
    const Eigen::VectorXd &x, &y;
    Eigen::VectorXd &ex, &ey;
    VecOut& ez;
    bool store_ez;   // write ez (else only its norm is taken)
    double* rz_max;  // if not null: receives ||rz||_inf (the pass reads every entry of rz)
  };

  // Per-block kernels, compiled for (Q, NC) = (3, 2) (B.fast: a 3-dim cone touching 2 columns, the CCP
  // shape) and for run-time sizes (0, 0: any block, orthant rows included).
  // out = W_k^{-1} u (inverse) or W_k u on block B (out may alias u).
  template <int Q>
  void scale(const NtScaling& W, const Block& B, bool inverse, const double* u, double* out) const {
    if (Q == 0 && B.soc < 0) {
      const double w = W.orth_w[B.row];
      out[0] = inverse ? u[0] / w : u[0] * w;
      return;
    }
    kernels::apply_wbar(W.wbar.data() + (B.row - P_.cones.num_nonneg), Q ? Q : B.q,
                        inverse ? W.inv_eta[B.soc] : W.eta[B.soc], inverse ? -1.0 : 1.0, W.inv_1pa[B.soc], u, out);
  }
  // out = G_k x (q entries) from the block's dense columns.
  template <int Q, int NC>
  void gather(const Block& B, const Eigen::VectorXd& x, double* out) const {
    const int q = Q ? Q : B.q, nc = NC ? NC : B.ncols;
    const double* Gk = gvals_.data() + B.gval_begin;
    const int* cols = cols_.data() + B.col_begin;
    for (int i = 0; i < q; ++i) out[i] = 0.0;
    for (int a = 0; a < nc; ++a) {
      const double xa = x[cols[a]];
      for (int i = 0; i < q; ++i) out[i] += Gk[a * q + i] * xa;
    }
  }
  // Sums X_k' v over blocks into acc_. Runs of consecutive fast blocks on the same two columns add into
  // two registers, flushed into acc_ when the columns change (no store/reload of acc_ per block, which
  // would chain every block to the previous one through memory).
  struct Accumulator {
    Eigen::VectorXd& acc;
    int c0 = -1, c1 = -1;
    double s0 = 0.0, s1 = 0.0;
    void flush() {
      if (c0 >= 0) {
        acc[c0] += s0;
        acc[c1] += s1;
      }
      c0 = c1 = -1;
      s0 = s1 = 0.0;
    }
  };
  template <int Q, int NC>
  void scatter_t(const Block& B, const double* Xk, const double* v, Accumulator& A) const {
    const int q = Q ? Q : B.q, nc = NC ? NC : B.ncols;
    const int* cols = cols_.data() + B.col_begin;
    if (NC == 2) {
      double d0 = 0.0, d1 = 0.0;
      for (int i = 0; i < q; ++i) {
        d0 += Xk[i] * v[i];
        d1 += Xk[q + i] * v[i];
      }
      if (cols[0] != A.c0 || cols[1] != A.c1) {
        A.flush();
        A.c0 = cols[0];
        A.c1 = cols[1];
      }
      A.s0 += d0;
      A.s1 += d1;
      return;
    }
    for (int a = 0; a < nc; ++a) {
      double d = 0.0;
      for (int i = 0; i < q; ++i) d += Xk[a * q + i] * v[i];
      A.acc[cols[a]] += d;
    }
  }

  // M = W_k^{-1} G_k of a fast block (2 columns of 3), the same operations wherever it is needed: M is
  // not stored (it would be one more m-sized array written per factorization and read per right-hand
  // side; recomputing it from G and W costs arithmetic only), so every pass gets the same bits.
  void fast_m(const NtScaling& W, const Block& B, double* M) const {
    const double* Gk = gvals_.data() + B.gval_begin;
    scale<3>(W, B, true, Gk, M);
    scale<3>(W, B, true, Gk + 3, M + 3);
  }
  // M of any block into the scratch mbuf_ (q x ncols, column-major); returns it.
  template <int Q, int NC>
  const double* block_m(const NtScaling& W, const Block& B) {
    const int q = Q ? Q : B.q, nc = NC ? NC : B.ncols;
    double* M = mbuf_.data();
    const double* Gk = gvals_.data() + B.gval_begin;
    for (int a = 0; a < nc; ++a) scale<Q>(W, B, true, Gk + a * q, M + a * q);
    return M;
  }

  template <int Q, int NC>
  void factor_block(const NtScaling& W, const Block& B) {
    // M = W_k^{-1} G_k; its Gram matrix M'M = G_k' W_k^{-2} G_k is this cone's block of H.
    const int nc = NC ? NC : B.ncols, q = Q ? Q : B.q;
    const double* M = block_m<Q, NC>(W, B);
    int t = B.pos_begin;
    for (int b = 0; b < nc; ++b) {
      const double* mb = M + b * q;
      for (int a = 0; a <= b; ++a) {
        const double* ma = M + a * q;
        double d = 0.0;
        for (int i = 0; i < q; ++i) d += ma[i] * mb[i];
        vals_[pos_[t++]] += d;
      }
    }
  }

  // ---- Vector groups: 4 contiguous fast blocks (3-dim cones on 2 columns), one AVX2 lane per block
  // (kernels::Cones4). Each lane does exactly the operations of the scalar per-block code above, in the
  // same order (no fused multiply-adds, target.h), and the sums into H, acc_ are taken lane by lane in
  // block order, so the results are bit-identical to the scalar path.
  // A group's values of G (gvals_) are stored in lane order (build_blocks): column a, component i of
  // block c at G[4 (3 a + i) + c]; M = W^{-1} G is computed from them in registers where needed.
  // GCC 12 reports every Cones4 here as "may be used uninitialized" once the loaders are inlined into
  // the AVX2 functions, although each is value-initialized and then fully assigned: silenced for these
  // kernels only.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
  SCANTWIN_SOCP_HOT static void load_cols4(const double* G, kernels::Cones4& c0, kernels::Cones4& c1) {
    for (int i = 0; i < 3; ++i) {
      kernels::load4(G + 4 * i, c0.v[i]);
      kernels::load4(G + 12 + 4 * i, c1.v[i]);
    }
  }
  SCANTWIN_SOCP_HOT static void store_cols4(const kernels::Cones4& c0, const kernels::Cones4& c1, double* G) {
    for (int i = 0; i < 3; ++i) {
      kernels::store4(c0.v[i], G + 4 * i);
      kernels::store4(c1.v[i], G + 12 + 4 * i);
    }
  }
  // Group g of run sg: its first row, cone and G value (see Segment).
  static int group_row(const Segment& sg, int g) { return sg.row0 + 12 * g; }
  static int group_soc(const Segment& sg, int g) { return sg.soc0 + 4 * g; }
  static int group_gval(const Segment& sg, int g) { return sg.gval0 + 24 * g; }
  // The group's scaling: wbar, 1/eta (inverse) or eta, 1/(1 + a).
  SCANTWIN_SOCP_HOT void group_scaling(const NtScaling& W, const Segment& sg, int g, bool inverse, kernels::Cones4& w,
                                       kernels::Lane4& f, kernels::Lane4& i1) const {
    const int j = group_soc(sg, g);
    kernels::load_cones4(W.wbar.data() + (group_row(sg, g) - P_.cones.num_nonneg), w);
    kernels::load4((inverse ? W.inv_eta : W.eta).data() + j, f);
    kernels::load4(W.inv_1pa.data() + j, i1);
  }
  // G_k x for the 4 blocks (gather<3, 2>: (0 + G0 x0) + G1 x1; the run's blocks share columns c0, c1).
  SCANTWIN_SOCP_HOT static void gather4(const Segment& sg, const kernels::Cones4& G0, const kernels::Cones4& G1,
                                        const Eigen::VectorXd& x, kernels::Cones4& g) {
    const double a = x[sg.c0], b = x[sg.c1];
    const kernels::Lane4 x0 = {a, a, a, a}, x1 = {b, b, b, b}, zero = {0.0, 0.0, 0.0, 0.0};
    for (int i = 0; i < 3; ++i) g.v[i] = (zero + G0.v[i] * x0) + G1.v[i] * x1;
  }
  // Adds the 4 blocks' d0, d1 (X_k' v) to the run's two sums in block order (scatter_t<3, 2>; the
  // accumulator is switched to the run's columns once per run, see the loops).
  SCANTWIN_SOCP_HOT static void accumulate4(const kernels::Lane4& d0, const kernels::Lane4& d1, Accumulator& A) {
    for (int c = 0; c < 4; ++c) {
      A.s0 += d0[c];
      A.s1 += d1[c];
    }
  }
  static void switch_columns(const Segment& sg, Accumulator& A) {
    if (sg.c0 != A.c0 || sg.c1 != A.c1) {
      A.flush();
      A.c0 = sg.c0;
      A.c1 = sg.c1;
    }
  }
  // factor_block<3, 2> / the fast path of do_factor: M = W^{-1} G, the entries (0,0), (0,1), (1,1) of
  // M'M per block into hb[entry][block].
  SCANTWIN_SOCP_HOT
  // Also rhs_group4 for rz = h (d0, d1) and, if qz is not null, for rz = qz (q0, q1), from the M in
  // registers.
  void factor_group4(const NtScaling& W, const Segment& sg, int g, const double* qz, double hb[3][4],
                     kernels::Lane4& d0, kernels::Lane4& d1, kernels::Lane4& q0, kernels::Lane4& q1) const {
    using kernels::Cones4;
    using kernels::Lane4;
    Cones4 w{}, G0{}, G1{}, M0{}, M1{}, v{};
    Lane4 ie{}, i1{};
    group_scaling(W, sg, g, true, w, ie, i1);
    load_cols4(gvals_.data() + group_gval(sg, g), G0, G1);
    kernels::apply_wbar4(w, ie, -1.0, i1, G0, M0);
    kernels::apply_wbar4(w, ie, -1.0, i1, G1, M1);
    kernels::load_cones4(P_.h.data() + group_row(sg, g), v);
    kernels::apply_wbar4(w, ie, -1.0, i1, v, v);
    kernels::dot3_4(M0, v, d0);
    kernels::dot3_4(M1, v, d1);
    if (qz) {
      kernels::load_cones4(qz + group_row(sg, g), v);
      kernels::apply_wbar4(w, ie, -1.0, i1, v, v);
      kernels::dot3_4(M0, v, q0);
      kernels::dot3_4(M1, v, q1);
    }
    const Lane4 h0 = (M0.v[0] * M0.v[0] + M0.v[1] * M0.v[1]) + M0.v[2] * M0.v[2];
    const Lane4 h1 = (M0.v[0] * M1.v[0] + M0.v[1] * M1.v[1]) + M0.v[2] * M1.v[2];
    const Lane4 h2 = (M1.v[0] * M1.v[0] + M1.v[1] * M1.v[1]) + M1.v[2] * M1.v[2];
    kernels::store4(h0, hb[0]);
    kernels::store4(h1, hb[1]);
    kernels::store4(h2, hb[2]);
  }
  // The fast path of reduced_solve: d0, d1 = M_k' (W_k^{-1} rz_k) per block (M as in factor_group4).
  SCANTWIN_SOCP_HOT
  void rhs_group4(const NtScaling& W, const Segment& sg, int g, const VecIn& rz, kernels::Lane4& d0,
                  kernels::Lane4& d1) const {
    using kernels::Cones4;
    Cones4 w{}, G0{}, G1{}, M0{}, M1{}, v{};
    kernels::Lane4 ie{}, i1{};
    group_scaling(W, sg, g, true, w, ie, i1);
    kernels::load_cones4(rz.data() + group_row(sg, g), v);
    kernels::apply_wbar4(w, ie, -1.0, i1, v, v);
    load_cols4(gvals_.data() + group_gval(sg, g), G0, G1);
    kernels::apply_wbar4(w, ie, -1.0, i1, G0, M0);
    kernels::apply_wbar4(w, ie, -1.0, i1, G1, M1);
    kernels::dot3_4(M0, v, d0);
    kernels::dot3_4(M1, v, d1);
  }
  // back_fast<4, BASE, RES> on a vector group. The residual's inf-norm goes into emax lane by lane
  // (max(e, |v|) keeping e when v is NaN, as std::max(e, std::abs(v)) does; a max does not depend on
  // the order, so the 4 lanes reduced at the end of the pass give the scalar code's value).
  template <bool BASE, bool RES>
  SCANTWIN_SOCP_HOT void back_group4(const NtScaling& W, const Segment& sg, int gi, const Eigen::VectorXd& xc,
                                     const VecIn& rc, const VecIn* base, VecOut& dz, const Target* t, Accumulator& A,
                                     kernels::Lane4& fin, kernels::Lane4& emax, kernels::Lane4& rmax) {
    using kernels::Cones4;
    using kernels::Lane4;
    const int o = group_row(sg, gi);
    Cones4 w{}, G0{}, G1{}, g{}, z{}, r{};
    Lane4 ie{}, i1{};
    group_scaling(W, sg, gi, true, w, ie, i1);
    load_cols4(gvals_.data() + group_gval(sg, gi), G0, G1);
    gather4(sg, G0, G1, xc, g);
    kernels::load_cones4(rc.data() + o, r);
    for (int i = 0; i < 3; ++i) z.v[i] = g.v[i] - r.v[i];  // subtract first, then scale
    kernels::apply_wbar4(w, ie, -1.0, i1, z, z);
    kernels::apply_wbar4(w, ie, -1.0, i1, z, z);
    if (BASE) {
      Cones4 b{};
      kernels::load_cones4(base->data() + o, b);
      for (int i = 0; i < 3; ++i) z.v[i] += b.v[i];
    }
    kernels::store_cones4(z, dz.data() + o);
    for (int i = 0; i < 3; ++i) fin += z.v[i] - z.v[i];  // stays 0 exactly while every entry is finite
    if (!RES) return;
    if (BASE || &t->x != &xc) gather4(sg, G0, G1, t->x, g);
    Lane4 et{};
    kernels::load4(W.eta.data() + group_soc(sg, gi), et);
    Cones4 w2{}, v{};
    kernels::apply_wbar4(w, et, 1.0, i1, z, w2);
    kernels::apply_wbar4(w, et, 1.0, i1, w2, w2);
    kernels::load_cones4(t->rz.data() + o, r);
    for (int i = 0; i < 3; ++i) v.v[i] = r.v[i] - (-w2.v[i] + g.v[i]);
    if (t->store_ez) kernels::store_cones4(v, t->ez.data() + o);
    for (int i = 0; i < 3; ++i) {
      const Lane4 a = v.v[i] < 0.0 ? -v.v[i] : v.v[i];
      emax = emax < a ? a : emax;
      const Lane4 b = r.v[i] < 0.0 ? -r.v[i] : r.v[i];
      rmax = rmax < b ? b : rmax;
    }
    Lane4 d0{}, d1{};
    kernels::dot3_4(G0, z, d0);
    kernels::dot3_4(G1, z, d1);
    accumulate4(d0, d1, A);
  }
#pragma GCC diagnostic pop

  // sum_k M_k' W_k^{-1} rz_k over the blocks of a segment between vector runs, into A.
  void rhs_scalar_segment(const NtScaling& W, const Segment& sg, const VecIn& rz, Accumulator& A) {
    const size_t nb = static_cast<size_t>(sg.k1);
    for (size_t k = static_cast<size_t>(sg.k0); k < nb;) {
      if (k + 4 <= nb && fast_run_[k] >= 4) {  // 4 independent blocks per step (see back_fast)
        const Block* Bs = blocks_.data() + k;
        double v[4][3], M[4][6];
        for (int c = 0; c < 4; ++c) scale<3>(W, Bs[c], true, rz.data() + Bs[c].row, v[c]);
        for (int c = 0; c < 4; ++c) fast_m(W, Bs[c], M[c]);
        for (int c = 0; c < 4; ++c) scatter_t<3, 2>(Bs[c], M[c], v[c], A);
        k += 4;
        continue;
      }
      const Block& B = blocks_[k++];
      if (B.fast) {
        double v[3], M[6];  // local: no store/reload through memory the accumulator might alias
        scale<3>(W, B, true, rz.data() + B.row, v);
        fast_m(W, B, M);
        scatter_t<3, 2>(B, M, v, A);
      } else if (B.ncols > 0) {
        scale<0>(W, B, true, rz.data() + B.row, buf_.data());
        scatter_t<0, 0>(B, block_m<0, 0>(W, B), buf_.data(), A);
      }
    }
  }

  // [dx; dy] of the reduced system for right-hand side (rx, ry, rz): rhs rx + sum_k M_k' W_k^{-1} rz_k.
  // For rz = the problem's h (the same storage: the first solve after each factorization, and the
  // initial point's), that sum was taken in the factorization pass while M was in registers (h_sum_,
  // the same operations in the same order).

  SCANTWIN_SOCP_HOT
  bool reduced_solve(const Eigen::VectorXd& rx, const Eigen::VectorXd& ry, const VecIn& rz, Eigen::VectorXd& dx,
                     Eigen::VectorXd& dy) {
    if (W_ == nullptr) throw std::logic_error("CholmodNormalBackend::solve_once before factor");
    const NtScaling& W = *W_;
    cholmod_common* c = common_.get();
    if (!B_) {  // right-hand side buffer, allocated once
      B_.reset(cholmod_l_allocate_dense(n_ + p_, 1, n_ + p_, CHOLMOD_REAL, c));
      if (!B_) return false;
    }
    const bool rz_is_h = rz.data() == P_.h.data() && rz.size() == P_.h.size();
    // The sum for rz_next of factor() was taken in the factorization pass: used once, by this solve.
    const bool rz_is_next = !rz_is_h && next_rz_ != nullptr && rz.data() == next_rz_ && rz.size() == P_.h.size();
    if (rz_is_next) next_rz_ = nullptr;
    if (!rz_is_h && !rz_is_next) {  // else: the sum was taken in the factorization pass (h_sum_, next_sum_)
      acc_.setZero();
      Accumulator A{acc_};
      for (const Segment& sg : segments_) {
        if (sg.ngroups > 0) {
          switch_columns(sg, A);
          for (int g = 0; g < sg.ngroups; ++g) {
            kernels::Lane4 d0{}, d1{};
            rhs_group4(W, sg, g, rz, d0, d1);
            accumulate4(d0, d1, A);
          }
          continue;
        }
        rhs_scalar_segment(W, sg, rz, A);
      }
      A.flush();
    }
    const Eigen::VectorXd& sum = rz_is_h ? h_sum_ : rz_is_next ? next_sum_ : acc_;
    double* bx = static_cast<double*>(B_->x);
    for (int j = 0; j < n_; ++j) bx[j] = rx[j] + sum[j];
    for (int k = 0; k < p_; ++k) bx[n_ + k] = ry[k];
    cholmod_dense* X = X_.release();
    cholmod_dense* Y = Y_.release();
    cholmod_dense* E = E_.release();
    const int ok = cholmod_l_solve2(CHOLMOD_A, L_.get(), B_.get(), nullptr, &X, nullptr, &Y, &E, c);
    X_.reset(X);
    Y_.reset(Y);
    E_.reset(E);
    if (!ok || !X) return false;
    const double* xx = static_cast<const double*>(X->x);
    dx = Eigen::Map<const Eigen::VectorXd>(xx, n_);
    dy = Eigen::Map<const Eigen::VectorXd>(xx + n_, p_);
    return dx.allFinite() && dy.allFinite();
  }

  // One block of back_substitute; returns the block's residual inf-norm (0 without a target). Fixed-size
  // blocks work on local arrays (kept in registers), run-time sized ones on the scratch buffer.
  template <int Q, int NC, bool BASE, bool RES>
  double back_block(const NtScaling& W, const Block& B, const Eigen::VectorXd& xc, const VecIn& rc, const VecIn* base,
                    double* z_out, const Target* t, Accumulator& A, double& fin, double& rmax) {
    const int q = Q ? Q : B.q, o = B.row;
    constexpr int QS = Q > 0 ? Q : 1;
    double gl[QS], zl[QS], wl[QS];
    double* g = Q > 0 ? gl : buf_.data();
    double* w2 = Q > 0 ? wl : buf_.data() + qmax_;
    double* z = Q > 0 ? zl : z_out;
    gather<Q, NC>(B, xc, g);
    // Subtract first (G dx ~ rz on active cones), then scale.
    if (Q == 0 && B.soc < 0) {
      const double w = W.orth_w[o];
      z[0] = (g[0] - rc[o]) / (w * w);
    } else {
      for (int i = 0; i < q; ++i) z[i] = g[i] - rc[o + i];
      scale<Q>(W, B, true, z, z);
      scale<Q>(W, B, true, z, z);
    }
    if (BASE)
      for (int i = 0; i < q; ++i) z[i] += (*base)[o + i];
    if (Q > 0)
      for (int i = 0; i < q; ++i) z_out[i] = z[i];
    for (int i = 0; i < q; ++i) fin += z[i] - z[i];
    if (!RES) return 0.0;
    // z block of the residual: rz - (G x - W^2 dz); x block: accumulate G_k' dz_k.
    if (BASE || &t->x != &xc) gather<Q, NC>(B, t->x, g);
    if (Q == 0 && B.soc < 0) {
      const double w = W.orth_w[o];
      w2[0] = z[0] * w * w;
    } else {
      scale<Q>(W, B, false, z, w2);
      scale<Q>(W, B, false, w2, w2);
    }
    double* ez = t->ez.data() + o;
    double e = 0.0;
    for (int i = 0; i < q; ++i) {
      const double v = t->rz[o + i] - (-w2[i] + g[i]);
      if (t->store_ez) ez[i] = v;
      e = std::max(e, std::abs(v));
      rmax = std::max(rmax, std::abs(t->rz[o + i]));
    }
    scatter_t<Q, NC>(B, gvals_.data() + B.gval_begin, z, A);
    return e;
  }

  // back_block for NB consecutive fast blocks, step by step over the NB blocks: the per-block work is
  // one long chain of dependent operations (gather, W^{-1} twice, W twice), so interleaving independent
  // blocks is what lets the processor overlap them. Same arithmetic per block as back_block<3, 2>.
  template <int NB, bool BASE, bool RES>
  double back_fast(const NtScaling& W, const Block* Bs, const Eigen::VectorXd& xc, const VecIn& rc, const VecIn* base,
                   VecOut& dz, const Target* t, Accumulator& A, double& fin, double& rmax) {
    const int l = P_.cones.num_nonneg;
    const double* wv[NB];
    double ie[NB], et[NB], i1[NB], g[NB][3], z[NB][3], w2[NB][3];
    for (int c = 0; c < NB; ++c) {
      const Block& B = Bs[c];
      wv[c] = W.wbar.data() + (B.row - l);
      ie[c] = W.inv_eta[B.soc];
      et[c] = W.eta[B.soc];
      i1[c] = W.inv_1pa[B.soc];
      gather<3, 2>(B, xc, g[c]);
    }
    // Subtract first (G dx ~ rz on active cones), then scale.
    for (int c = 0; c < NB; ++c)
      for (int i = 0; i < 3; ++i) z[c][i] = g[c][i] - rc[Bs[c].row + i];
    for (int c = 0; c < NB; ++c) kernels::apply_wbar(wv[c], 3, ie[c], -1.0, i1[c], z[c], z[c]);
    for (int c = 0; c < NB; ++c) kernels::apply_wbar(wv[c], 3, ie[c], -1.0, i1[c], z[c], z[c]);
    for (int c = 0; c < NB; ++c)
      for (int i = 0; i < 3; ++i) {
        if (BASE) z[c][i] += (*base)[Bs[c].row + i];
        dz[Bs[c].row + i] = z[c][i];
        fin += z[c][i] - z[c][i];
      }
    if (!RES) return 0.0;
    if (BASE || &t->x != &xc)
      for (int c = 0; c < NB; ++c) gather<3, 2>(Bs[c], t->x, g[c]);
    for (int c = 0; c < NB; ++c) kernels::apply_wbar(wv[c], 3, et[c], 1.0, i1[c], z[c], w2[c]);
    for (int c = 0; c < NB; ++c) kernels::apply_wbar(wv[c], 3, et[c], 1.0, i1[c], w2[c], w2[c]);
    double e = 0.0;
    for (int c = 0; c < NB; ++c)
      for (int i = 0; i < 3; ++i) {
        const int r = Bs[c].row + i;
        const double v = t->rz[r] - (-w2[c][i] + g[c][i]);
        if (t->store_ez) t->ez[r] = v;
        e = std::max(e, std::abs(v));
        rmax = std::max(rmax, std::abs(t->rz[r]));
      }
    for (int c = 0; c < NB; ++c) scatter_t<3, 2>(Bs[c], gvals_.data() + Bs[c].gval_begin, z[c], A);
    return e;
  }

  template <bool BASE, bool RES>
  SCANTWIN_SOCP_HOT
  double back_loop(const Eigen::VectorXd& xc, const VecIn& rc, const VecIn* base, VecOut& dz, const Target* t) {
    constexpr int NB = 4;
    const NtScaling& W = *W_;
    double e = 0.0;
    Accumulator A{acc_};
    // Finiteness of dz, in the same pass: x - x is 0 for finite x, NaN otherwise (sums stay 0 exactly).
    double fin = 0.0, rmax = 0.0;
    kernels::Lane4 fin4 = {0.0, 0.0, 0.0, 0.0}, emax4 = {0.0, 0.0, 0.0, 0.0}, rmax4 = {0.0, 0.0, 0.0, 0.0};
    for (const Segment& sg : segments_) {
      if (sg.ngroups > 0) {
        if (RES) switch_columns(sg, A);
        for (int g = 0; g < sg.ngroups; ++g) back_group4<BASE, RES>(W, sg, g, xc, rc, base, dz, t, A, fin4, emax4, rmax4);
        continue;
      }
      const size_t nb = static_cast<size_t>(sg.k1);
      for (size_t k = static_cast<size_t>(sg.k0); k < nb;) {
        if (k + NB <= nb && fast_run_[k] >= NB) {
          e = std::max(e, back_fast<NB, BASE, RES>(W, blocks_.data() + k, xc, rc, base, dz, t, A, fin, rmax));
          k += NB;
          continue;
        }
        const Block& B = blocks_[k++];
        double* z = dz.data() + B.row;
        const double eb = B.fast ? back_block<3, 2, BASE, RES>(W, B, xc, rc, base, z, t, A, fin, rmax)
                                 : back_block<0, 0, BASE, RES>(W, B, xc, rc, base, z, t, A, fin, rmax);
        e = std::max(e, eb);
      }
    }
    dz_finite_ = fin == 0.0 && fin4[0] == 0.0 && fin4[1] == 0.0 && fin4[2] == 0.0 && fin4[3] == 0.0;
    for (int c = 0; c < 4; ++c) e = std::max(e, emax4[c]);
    if (RES && t->rz_max) {
      for (int c = 0; c < 4; ++c) rmax = std::max(rmax, rmax4[c]);
      *t->rz_max = rmax;
    }
    A.flush();
    return e;
  }

  // dz = base + W^{-2}(G xc - rc) block by block (base may be null: 0). With a target, also its residual
  // e = r - K (x, y, dz) (same arithmetic as kkt_residual) and returns ||e||_inf; else returns 0.
  double back_substitute(const Eigen::VectorXd& xc, const VecIn& rc, const VecIn* base, VecOut& dz, const Target* t) {
    const Eigen::Index m = P_.cones.num_rows;
    if (dz.size() != m || (t && t->ez.size() != m)) throw std::logic_error("back_substitute: dz, ez must have m entries");
    if (!t) {
      if (base) return back_loop<true, false>(xc, rc, base, dz, t);
      return back_loop<false, false>(xc, rc, base, dz, t);
    }
    acc_.setZero();
    double e = base ? back_loop<true, true>(xc, rc, base, dz, t) : back_loop<false, true>(xc, rc, base, dz, t);
    t->ex = acc_;
    if (p_ > 0) t->ex.noalias() += P_.A.transpose() * t->y;
    t->ex = t->rx - t->ex;
    t->ey.noalias() = P_.A * t->x;
    t->ey = t->ry - t->ey;
    e = std::max(e, t->ex.lpNorm<Eigen::Infinity>());
    if (t->ey.size()) e = std::max(e, t->ey.lpNorm<Eigen::Infinity>());
    return std::isfinite(e) ? e : std::numeric_limits<double>::infinity();
  }

  // Blocks in order, each an orthant row or a cone with its dense columns. 4 consecutive fast blocks on
  // the same two columns whose rows, cones and G values are consecutive (always the case for
  // consecutive 3-dim cones; checked, not assumed) form a vector group, taken greedily from the left:
  // a group's G values are stored in lane order and its blocks get no Block, columns, positions or
  // run entry (the passes read nothing per block in a run; at N = 100,000 those would be 16.8 MB
  // written and never read); the other blocks are stored one by one. Groups are found as the blocks
  // stream by (at most 4 pending fast blocks), so the layout is that of building every block and
  // grouping after.
  void build_blocks() {
    const ConeLayout& K = P_.cones;
    const auto& Gr = P_.Gr;  // the scaled G, row-major (equilibration.h)
    const int* gout = Gr.outerIndexPtr();
    const int* gin = Gr.innerIndexPtr();
    const double* gval = Gr.valuePtr();
    struct Pending {
      Block B;
      int c[2];
      double g[6];  // column-major 3 x 2
    };
    Pending pend[4];
    int npend = 0;
    std::vector<int> cs;      // one block's columns (buffer reused)
    std::vector<double> gb;   // one block's values, column-major q x ncols (buffer reused)
    size_t groups = 0;
    segments_.clear();
    auto store_single = [&](Block B, const int* c, const double* g) {
      B.col_begin = static_cast<int>(cols_.size());
      B.gval_begin = static_cast<int>(gvals_.size());
      B.pos_begin = static_cast<int>(pos_count_);
      cols_.insert(cols_.end(), c, c + B.ncols);
      gvals_.insert(gvals_.end(), g, g + static_cast<size_t>(B.q) * B.ncols);
      pos_count_ += static_cast<size_t>(B.ncols) * (B.ncols + 1) / 2;
      const int kk = static_cast<int>(blocks_.size());
      blocks_.push_back(B);  // also blocks with no columns (dz_k = -W_k^{-2} rz_k)
      Segment* last = segments_.empty() ? nullptr : &segments_.back();
      if (last && last->ngroups == 0)
        ++last->k1;
      else
        segments_.push_back(Segment{kk, kk + 1, 0, 0, 0, 0, -1, -1, -1, -1, -1});
    };
    auto store_group = [&](const Pending* Pg) {
      const int gval0 = static_cast<int>(gvals_.size());
      // G[4 (3 a + i) + c] = column a, component i of block c, so that they load as 6 whole vectors.
      double lanes[24];
      for (int c = 0; c < 4; ++c)
        for (int a = 0; a < 2; ++a)
          for (int i = 0; i < 3; ++i) lanes[4 * (3 * a + i) + c] = Pg[c].g[3 * a + i];
      gvals_.insert(gvals_.end(), lanes, lanes + 24);
      ++groups;
      const Block& B = Pg[0].B;
      const int kk = static_cast<int>(blocks_.size());
      Segment* last = segments_.empty() ? nullptr : &segments_.back();
      if (last && last->ngroups > 0 && last->c0 == Pg[0].c[0] && last->c1 == Pg[0].c[1] &&
          B.row == group_row(*last, last->ngroups) && B.soc == group_soc(*last, last->ngroups) &&
          gval0 == group_gval(*last, last->ngroups))
        ++last->ngroups;
      else
        segments_.push_back(Segment{kk, kk, 1, B.row, B.soc, gval0, Pg[0].c[0], Pg[0].c[1], -1, -1, -1});
    };
    auto is_group = [&]() {
      bool ok = true;
      for (int c = 1; ok && c < 4; ++c)
        ok = pend[c].B.row == pend[0].B.row + 3 * c && pend[c].B.soc == pend[0].B.soc + c &&
             pend[c].c[0] == pend[0].c[0] && pend[c].c[1] == pend[0].c[1];
      return ok;  // G values consecutive: pending blocks are consecutive blocks, 6 values each
    };
    auto flush_pending = [&]() {
      for (int c = 0; c < npend; ++c) store_single(pend[c].B, pend[c].c, pend[c].g);
      npend = 0;
    };
    auto add_block = [&](int soc, int row, int q) {
      Block B{soc, row, q, 0, 0, 0, 0, false};
      cs.clear();
      for (int k = gout[row]; k < gout[row + q]; ++k) cs.push_back(gin[k]);
      std::sort(cs.begin(), cs.end());
      cs.erase(std::unique(cs.begin(), cs.end()), cs.end());
      B.ncols = static_cast<int>(cs.size());
      B.fast = soc >= 0 && q == 3 && B.ncols == 2;
      gb.assign(static_cast<size_t>(q) * cs.size(), 0.0);
      for (int i = row; i < row + q; ++i)
        for (int k = gout[i]; k < gout[i + 1]; ++k) {
          const int a = static_cast<int>(std::lower_bound(cs.begin(), cs.end(), gin[k]) - cs.begin());
          gb[static_cast<size_t>(a) * q + (i - row)] += gval[k];
        }
      if (!B.fast) {
        flush_pending();
        store_single(B, cs.data(), gb.data());
        return;
      }
      Pending& pb = pend[npend++];
      pb.B = B;
      pb.c[0] = cs[0];
      pb.c[1] = cs[1];
      std::copy(gb.begin(), gb.end(), pb.g);
      if (npend < 4) return;
      if (is_group()) {
        store_group(pend);
        npend = 0;
      } else {  // the first pending block is a single one; the other three may start a group
        store_single(pend[0].B, pend[0].c, pend[0].g);
        for (int c = 0; c < 3; ++c) pend[c] = pend[c + 1];
        npend = 3;
      }
    };
    reserve_block_storage();
    for (int i = 0; i < K.num_nonneg; ++i) add_block(-1, i, 1);
    for (int j = 0; j < K.num_soc(); ++j) add_block(j, K.soc_offsets[j], K.soc_dims[j]);
    flush_pending();
    finish_blocks(groups > 0);
  }

  // Capacities from upper bounds, so that no array grows (in a solve's arena a grown-out buffer is
  // memory touched for nothing; reserved but unused capacity is never touched): a block of q rows
  // holding e entries has at most min(n, e) columns and q min(n, e) values.
  void reserve_block_storage() {
    const ConeLayout& K = P_.cones;
    const int* gout = P_.Gr.outerIndexPtr();
    size_t gcap = 0, ccap = 0;
    auto bound = [&](int row, int q) {
      const size_t nc = std::min<size_t>(static_cast<size_t>(n_), static_cast<size_t>(gout[row + q] - gout[row]));
      gcap += static_cast<size_t>(q) * nc;
      ccap += nc;
    };
    for (int i = 0; i < K.num_nonneg; ++i) bound(i, 1);
    for (int j = 0; j < K.num_soc(); ++j) bound(K.soc_offsets[j], K.soc_dims[j]);
    gvals_.reserve(gcap);
    cols_.reserve(ccap);
    blocks_.reserve(static_cast<size_t>(K.num_nonneg) + K.num_soc());
  }

  // After the blocks: the lengths of the runs of fast blocks and the per-block work buffers' sizes.
  void finish_blocks(bool any_group) {
    fast_run_.assign(blocks_.size() + 1, 0);
    for (size_t k = blocks_.size(); k-- > 0;) fast_run_[k] = blocks_[k].fast ? fast_run_[k + 1] + 1 : 0;
    size_t mmax = any_group ? 6 : 1;
    if (any_group) qmax_ = std::max(qmax_, 3);
    for (const Block& B : blocks_) {
      qmax_ = std::max(qmax_, B.q);
      mmax = std::max(mmax, static_cast<size_t>(B.q) * static_cast<size_t>(B.ncols));
    }
    buf_.resize(2 * static_cast<size_t>(qmax_));
    mbuf_.resize(mmax);
  }

  void build_pattern() {
    const int N = n_ + p_;
    std::vector<std::pair<int, int>> entries;  // (col, row), row <= col
    for (int j = 0; j < N; ++j) entries.emplace_back(j, j);
    const Block* prev = nullptr;  // consecutive blocks often touch the same columns: add those once
    for (const Block& B : blocks_) {
      if (prev && prev->ncols == B.ncols &&
          std::equal(cols_.begin() + B.col_begin, cols_.begin() + B.col_begin + B.ncols,
                     cols_.begin() + prev->col_begin))
        continue;
      prev = &B;
      for (int b = 0; b < B.ncols; ++b)
        for (int a = 0; a <= b; ++a) entries.emplace_back(cols_[B.col_begin + b], cols_[B.col_begin + a]);
    }
    for (const Segment& sg : segments_)  // the runs' blocks (no Block entries) share columns c0 < c1
      if (sg.ngroups > 0) {
        entries.emplace_back(sg.c0, sg.c0);
        entries.emplace_back(sg.c1, sg.c0);
        entries.emplace_back(sg.c1, sg.c1);
      }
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
    for (Segment& sg : segments_)
      if (sg.ngroups > 0) {  // the run's blocks share columns, hence positions (0,0), (0,1), (1,1)
        sg.p0 = find(sg.c0, sg.c0);
        sg.p1 = find(sg.c0, sg.c1);
        sg.p2 = find(sg.c1, sg.c1);
      }
    for (int i = 0; i < n_; ++i)
      for (Eigen::SparseMatrix<double>::InnerIterator e(P_.A, i); e; ++e) {
        a_pos_.push_back(find(i, n_ + static_cast<int>(e.row())));
        a_val_.push_back(e.value());
      }
  }

  double reg_;
  int n_ = 0, p_ = 0;
  // Per-block arrays of O(m) size on huge pages too (huge_alloc.h: a cold solve's first touch).
  template <class T>
  using HugeVector = std::vector<T, HugePageAllocator<T>>;
  HugeVector<Block> blocks_;
  HugeVector<int> cols_;
  std::vector<double, HugePageAllocator<double>> gvals_;
  size_t pos_count_ = 0;
  HugeVector<int> pos_;
  std::vector<int> diag_pos_, a_pos_;
  std::vector<double> a_val_, vals_;
  HugeVector<int> fast_run_;  // number of consecutive fast blocks from block k on
  std::vector<Segment> segments_;
  DenseGroups groups_;  // the segments' vector runs, for the residual pass (dense_groups)
  int qmax_ = 1;
  std::vector<double> buf_;    // two block-sized scratch vectors
  std::vector<double> mbuf_;   // one block's M = W_k^{-1} G_k (q x ncols), block_m
  Eigen::VectorXd acc_, cx_, cy_;
  bool dz_finite_ = false;  // every entry of the last back-substitution's dz is finite (back_loop)
  Eigen::VectorXd h_sum_;  // sum_k M_k' W_k^{-1} h_k of the current factorization (do_factor)
  Eigen::VectorXd next_sum_;  // the same for factor()'s rz_next, valid while next_rz_ is not null
  const double* next_rz_ = nullptr;
  CholmodCommon common_;  // declared before the objects it frees (destroyed after them)
  std::unique_ptr<cholmod_sparse, CholmodSparseDeleter> K_{nullptr, CholmodSparseDeleter{nullptr}};
  std::unique_ptr<cholmod_factor, CholmodFactorDeleter> L_{nullptr, CholmodFactorDeleter{common_.get()}};
  std::unique_ptr<cholmod_dense, CholmodDenseDeleter> B_{nullptr, CholmodDenseDeleter{common_.get()}};
  // Solution and workspace of cholmod_l_solve2, allocated on the first solve and reused.
  std::unique_ptr<cholmod_dense, CholmodDenseDeleter> X_{nullptr, CholmodDenseDeleter{common_.get()}};
  std::unique_ptr<cholmod_dense, CholmodDenseDeleter> Y_{nullptr, CholmodDenseDeleter{common_.get()}};
  std::unique_ptr<cholmod_dense, CholmodDenseDeleter> E_{nullptr, CholmodDenseDeleter{common_.get()}};
};

}  // namespace

std::unique_ptr<KktBackend> make_cholmod_backend(const ScaledProblem& P, double regularization) {
  return std::make_unique<CholmodNormalBackend>(P, regularization);
}

}  // namespace scantwin::socp
