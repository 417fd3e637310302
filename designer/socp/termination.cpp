#include "designer/socp/termination.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "designer/socp/cone_kernels.h"
#include "designer/socp/target.h"

namespace scantwin::socp {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
double unscaled_norm(const Eigen::VectorXd& v, const Eigen::VectorXd& scale) {
  return v.size() ? v.cwiseQuotient(scale).norm() : 0.0;
}
// || (v + t w) ./ scale || without an m-sized temporary.
double unscaled_norm(const Eigen::VectorXd& v, double t, const Eigen::VectorXd& w, const Eigen::VectorXd& scale) {
  double acc = 0.0;
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    const double e = (v[i] + t * w[i]) / scale[i];
    acc += e * e;
  }
  return std::sqrt(acc);
}
}  // namespace

namespace {
using namespace kernels;  // Lane4, and the Mask4 of SCANTWIN_SHUFFLE4
SCANTWIN_SOCP_HOT inline double lane_sum(const Lane4& v) { return (v[0] + v[1]) + (v[2] + v[3]); }

// One pass over the rows of G: rz = G x + s - tau h (each row's sum over its columns ascending), G'z
// and the cone-row sums. With STEP, each row's z and s are first stepped (zo = z0 + alpha dz,
// so = s0 + alpha ds, written out) and the residuals are those of the stepped values; the caller
// (residual_pass) takes the NT scaling chunk by chunk right after the chunk's rows.
// The rows of 4-cone groups (groups, optional: DenseGroups) go 4 rows per vector, their G values from
// the groups' dense lane-ordered copy: rz and every entry the pass writes have the values of the
// row-by-row code (G x per row is (0 + G_r,c0 x_c0) + G_r,c1 x_c1 either way, up to the sign of an exact
// zero), but the sums over rows (G'z and the six cone-row sums) are taken as 4 partial sums, one per
// vector lane, added up at the end (or when the groups' columns change): the same terms in another
// order, and the largest scalar loop of an iteration runs 4 rows at a time. hsde_residuals and the
// step's pass run the same code, so they agree bit for bit.
// The member functions are forced inline into residual_pass (one object on its stack), so that the
// running sums stay in registers as local variables would.
template <bool STEP>
class ResidualPass {
 public:
  SCANTWIN_SOCP_HOT_INLINE ResidualPass(const ScaledProblem& P, const Eigen::VectorXd& x, const double* zp,
                                        const double* sp, const ConeStep* st, double* zo, double* so, Eigen::Index m,
                                        double tau, HsdeResiduals& r, const DenseGroups* groups)
      : P_(P), op_(P.Gr.outerIndexPtr()), ip_(P.Gr.innerIndexPtr()), vp_(P.Gr.valuePtr()), xp_(x.data()),
        hp_(P.h.data()), zp_(zp), sp_(sp), st_(st), zo_(zo), so_(so), tau_(tau), l_(P.cones.num_nonneg),
        tau4_{tau, tau, tau, tau}, alpha4_{alpha(), alpha(), alpha(), alpha()},
        runs_(groups ? &groups->runs : nullptr), groups_(groups) {
    r.rx.setZero(x.size());
    gz_ = r.rx.data();
    if (r.rz.size() != m) throw std::logic_error("hsde_residuals: r.rz must have m entries");
    rzp_ = r.rz.data();
  }

  SCANTWIN_SOCP_HOT_INLINE void orthant_rows() {
    for (int i = 0; i < l_; ++i) rows(i, i + 1, P_.EGb[i], P_.EGb_inv[i]);
  }

  // Cones from the next one not done up to (at least) j1: groups where they are, else row by row (each
  // mode puts out the other's G'z sums first, so that every column's sum lives in one place at a
  // time). A group may end past j1 (its rows are then done before the next chunk's scaling needs them).
  SCANTWIN_SOCP_HOT_INLINE void cones_up_to(int j1) {
    while (jnext_ < j1) {
      const int j = jnext_;
      while (runs_ && run_ < runs_->size() && (*runs_)[run_].soc0 + 4 * (*runs_)[run_].ngroups <= j) {
        ++run_;
        gi_ = 0;
      }
      if (runs_ && run_ < runs_->size() && (*runs_)[run_].soc0 + 4 * gi_ == j) {
        const DenseGroups::Run& R = (*runs_)[run_];
        put_out_columns();
        group(j, R.c0, R.c1, groups_->values + R.gval0 + 24 * gi_);
        if (++gi_ == R.ngroups) {
          ++run_;
          gi_ = 0;
        }
        jnext_ += 4;
        continue;
      }
      put_out_lanes();
      const Eigen::Index i0 = P_.cones.soc_offsets[j];
      rows(i0, i0 + P_.cones.soc_dims[j], P_.EGb[l_ + j], P_.EGb_inv[l_ + j]);
      ++jnext_;
    }
  }

  // Adds up the partial sums and fills r; returns whether every stepped entry is finite (true
  // without STEP).
  SCANTWIN_SOCP_HOT_INLINE bool finish(const Eigen::VectorXd& x, const Eigen::VectorXd& y, double kappa,
                                       HsdeResiduals& r) {
    put_out_columns();
    put_out_lanes();
    bad_ |= !(lbad_[0] == 0.0 && lbad_[1] == 0.0 && lbad_[2] == 0.0 && lbad_[3] == 0.0);
    sz_ += lane_sum(lsz_);
    hz_ += lane_sum(lhz_);
    s2_ += lane_sum(ls2_);
    z2_ += lane_sum(lz2_);
    rz2_ += lane_sum(lrz2_);
    gs2_ += lane_sum(lgs2_);
    r.rx += tau_ * P_.c;
    if (P_.A.rows() > 0) r.rx += P_.A.transpose() * y;
    r.ry = P_.A * x - tau_ * P_.b;
    r.sz = sz_;
    r.hz = hz_;
    r.s2 = s2_;
    r.z2 = z2_;
    r.rz2 = rz2_;
    r.gs2 = gs2_;
    r.rt = kappa + P_.c.dot(x) + P_.b.dot(y) + hz_;
    return !bad_;
  }

 private:
  double alpha() const { return STEP ? st_->alpha : 0.0; }

  // Row by row, the G'z sums of the two most recently used columns are held in registers (c0, c1: their
  // running values, loaded when a column is taken in and stored back when it is put out), not updated
  // in memory per row (through memory every row's update would wait for the previous row's store).
  SCANTWIN_SOCP_HOT_INLINE void add_gz(int c, double v) {
    if (c == c0_) {
      g0_ += v;
    } else if (c == c1_) {
      g1_ += v;
    } else {  // put out the older column (c1), take c in as the newest
      if (c1_ >= 0) gz_[c1_] = g1_;
      c1_ = c0_;
      g1_ = g0_;
      c0_ = c;
      g0_ = gz_[c] + v;
    }
  }
  SCANTWIN_SOCP_HOT_INLINE void put_out_columns() {
    if (c1_ >= 0) gz_[c1_] = g1_;
    if (c0_ >= 0) gz_[c0_] = g0_;
    c0_ = c1_ = -1;
  }
  SCANTWIN_SOCP_HOT_INLINE void put_out_lanes() {
    if (vc0_ >= 0) {
      gz_[vc0_] += lane_sum(lg0_);
      gz_[vc1_] += lane_sum(lg1_);
    }
    vc0_ = vc1_ = -1;
    lg0_ = lg1_ = kZero;
  }

  // Rows i0 .. i1 - 1 of one block (an orthant row or a cone), whose rows share the scale E_G = eg.
  SCANTWIN_SOCP_HOT_INLINE void rows(Eigen::Index i0, Eigen::Index i1, double eg, double ie) {
    for (Eigen::Index i = i0; i < i1; ++i) {
      double gx = 0.0, zi, si;
      if (STEP) {  // the arithmetic of a separate step pass (z + alpha dz, s + alpha ds)
        zi = st_->z0[i] + st_->alpha * st_->dz[i];
        si = st_->s0[i] + st_->alpha * st_->ds[i];
        zo_[i] = zi;
        so_[i] = si;
        bad_ |= (zi - zi != 0.0) | (si - si != 0.0);  // x - x is NaN exactly for infinite or NaN x
      } else {
        zi = zp_[i];
        si = sp_[i];
      }
      for (auto k = op_[i]; k < op_[i + 1]; ++k) {
        gx += vp_[k] * xp_[ip_[k]];
        add_gz(ip_[k], vp_[k] * zi);
      }
      const double rzi = gx + (si - tau_ * hp_[i]);
      rzp_[i] = rzi;
      const double se = si * ie, ze = zi * eg, re = rzi * ie, ge = (rzi + tau_ * hp_[i]) * ie;
      sz_ += si * zi;
      hz_ += hp_[i] * zi;
      s2_ += se * se;
      z2_ += ze * ze;
      rz2_ += re * re;
      gs2_ += ge * ge;
    }
  }

  // The 12 rows of the group at cones j .. j + 3 on columns a < b with values G (24, lane order), as 3
  // vectors of 4 consecutive rows; the G'z lane sums go to the group columns vc0, vc1.
  SCANTWIN_SOCP_HOT_INLINE void group(int j, int a, int b, const double* G) {
    const Eigen::Index r0 = P_.cones.soc_offsets[j];
    if (a != vc0_ || b != vc1_) {
      put_out_lanes();
      vc0_ = a;
      vc1_ = b;
    }
    const Lane4 x0 = {xp_[a], xp_[a], xp_[a], xp_[a]}, x1 = {xp_[b], xp_[b], xp_[b], xp_[b]};
    // Column a's values of the 12 rows in row order (a 4 x 3 transpose of the lane order, as
    // store_cones4 does), and column b's.
    double ga[12], gb[12];
    Cones4 ca{}, cb{};
    for (int i = 0; i < 3; ++i) {
      kernels::load4(G + 4 * i, ca.v[i]);
      kernels::load4(G + 12 + 4 * i, cb.v[i]);
    }
    kernels::store_cones4(ca, ga);
    kernels::store_cones4(cb, gb);
    Lane4 e4{}, i4{};
    kernels::load4(P_.EGb.data() + l_ + j, e4);
    kernels::load4(P_.EGb_inv.data() + l_ + j, i4);
    // Per-row scales of the 3 row vectors: rows of cone c = rows 3c .. 3c + 2.
    const Lane4 eg[3] = {SCANTWIN_SHUFFLE4(e4, e4, 0, 0, 0, 1), SCANTWIN_SHUFFLE4(e4, e4, 1, 1, 2, 2),
                         SCANTWIN_SHUFFLE4(e4, e4, 2, 3, 3, 3)};
    const Lane4 ie[3] = {SCANTWIN_SHUFFLE4(i4, i4, 0, 0, 0, 1), SCANTWIN_SHUFFLE4(i4, i4, 1, 1, 2, 2),
                         SCANTWIN_SHUFFLE4(i4, i4, 2, 3, 3, 3)};
    for (int t = 0; t < 3; ++t) {
      const Eigen::Index i = r0 + 4 * t;
      Lane4 va{}, vb{};
      kernels::load4(ga + 4 * t, va);
      kernels::load4(gb + 4 * t, vb);
      Lane4 zi{}, si{}, hi{};
      if (STEP) {
        Lane4 z0{}, dz{}, s0{}, ds{};
        kernels::load4(st_->z0 + i, z0);
        kernels::load4(st_->dz + i, dz);
        kernels::load4(st_->s0 + i, s0);
        kernels::load4(st_->ds + i, ds);
        zi = z0 + alpha4_ * dz;
        si = s0 + alpha4_ * ds;
        kernels::store4(zi, zo_ + i);
        kernels::store4(si, so_ + i);
        lbad_ += (zi - zi) + (si - si);  // stays 0 exactly while every entry is finite
      } else {
        kernels::load4(zp_ + i, zi);
        kernels::load4(sp_ + i, si);
      }
      kernels::load4(hp_ + i, hi);
      const Lane4 gx = (kZero + va * x0) + vb * x1;  // the row loop's sum, columns ascending
      const Lane4 rzi = gx + (si - tau4_ * hi);
      kernels::store4(rzi, rzp_ + i);
      const Lane4 se = si * ie[t], ze = zi * eg[t], re = rzi * ie[t], ge = (rzi + tau4_ * hi) * ie[t];
      lsz_ += si * zi;
      lhz_ += hi * zi;
      ls2_ += se * se;
      lz2_ += ze * ze;
      lrz2_ += re * re;
      lgs2_ += ge * ge;
      lg0_ += va * zi;
      lg1_ += vb * zi;
    }
  }

  static constexpr Lane4 kZero = {0.0, 0.0, 0.0, 0.0};
  const ScaledProblem& P_;
  // G (row-major), x, h; the iterate's z, s (without STEP) or the step (with it) and its outputs.
  const int* op_;
  const int* ip_;
  const double* vp_;
  const double* xp_;
  const double* hp_;
  const double* zp_;
  const double* sp_;
  const ConeStep* st_;
  double* zo_;
  double* so_;
  const double tau_;
  const int l_;
  const Lane4 tau4_, alpha4_;
  double* gz_ = nullptr;   // G'z, accumulated in r.rx
  double* rzp_ = nullptr;  // r.rz
  // Row by row: the cone-row sums, the G'z columns held in registers, and whether a stepped entry is
  // not finite.
  double sz_ = 0, hz_ = 0, s2_ = 0, z2_ = 0, rz2_ = 0, gs2_ = 0;
  int c0_ = -1, c1_ = -1;
  double g0_ = 0.0, g1_ = 0.0;
  bool bad_ = false;
  // 4 rows per vector: the lane sums, and the G'z lane sums of the group columns vc0, vc1.
  Lane4 lsz_ = kZero, lhz_ = kZero, ls2_ = kZero, lz2_ = kZero, lrz2_ = kZero, lgs2_ = kZero, lbad_ = kZero;
  Lane4 lg0_ = kZero, lg1_ = kZero;
  int vc0_ = -1, vc1_ = -1;
  // Where cones_up_to stands: the next cone, and the run and group of the 4-cone groups.
  const std::vector<DenseGroups::Run>* runs_;
  const DenseGroups* groups_;
  size_t run_ = 0;
  int gi_ = 0, jnext_ = 0;
};

// The residual pass (ResidualPass); with STEP also the NT scaling of the stepped point and the
// predictor's qz, taken chunk by chunk right after the chunk's rows (nt_scaling_chunk: the same values
// as the whole pass; scaling_ok false if the scaling does not exist). Returns whether every stepped
// entry is finite (true without STEP).
template <bool STEP>
SCANTWIN_SOCP_HOT bool residual_pass(const ScaledProblem& P, const Eigen::VectorXd& x, const Eigen::VectorXd& y,
                                     const double* zp, const double* sp, const ConeStep* st, double* zo, double* so,
                                     Eigen::Index m, double tau, double kappa, HsdeResiduals& r,
                                     NtScaling* W, double* qz, bool* scaling_ok, const DenseGroups* groups) {
  ResidualPass<STEP> pass(P, x, zp, sp, st, zo, so, m, tau, r, groups);
  const ConeLayout& K = P.cones;
  pass.orthant_rows();
  if (!STEP) {
    pass.cones_up_to(K.num_soc());
  } else {
    // Chunks of cones small enough that their s, z, rz are still in cache for the scaling.
    constexpr int kChunk = 1024;
    const double* rz = r.rz.data();
    prepare_nt_scaling(K, *W);
    bool ok = nt_scaling_chunk(K, so, zo, *W, rz, qz, 0, 0, true);
    for (int j0 = 0; j0 < K.num_soc(); j0 += kChunk) {
      const int j1 = std::min(K.num_soc(), j0 + kChunk);
      pass.cones_up_to(j1);
      if (ok) ok = nt_scaling_chunk(K, so, zo, *W, rz, qz, j0, j1, false);
    }
    *scaling_ok = ok;
  }
  return pass.finish(x, y, kappa, r);
}
}  // namespace

void hsde_residuals(const ScaledProblem& P, const Eigen::VectorXd& x, const Eigen::VectorXd& y, const VecIn& z,
                    const VecIn& s, double tau, double kappa, HsdeResiduals& r, const DenseGroups* groups) {
  if (z.size() != s.size()) throw std::logic_error("hsde_residuals: z and s must have m entries");
  residual_pass<false>(P, x, y, z.data(), s.data(), nullptr, nullptr, nullptr, s.size(), tau, kappa, r, nullptr,
                       nullptr, nullptr, groups);
}

bool step_residuals_and_scaling(const ScaledProblem& P, const Eigen::VectorXd& x, const Eigen::VectorXd& y,
                                const ConeStep& step, VecOut z, VecOut s, double tau, double kappa, HsdeResiduals& r,
                                NtScaling& W, VecOut qz, bool& scaling_ok, const DenseGroups* groups) {
  if (z.size() != s.size() || qz.size() != s.size())
    throw std::logic_error("step_residuals_and_scaling: z, s and qz must have m entries");
  return residual_pass<true>(P, x, y, nullptr, nullptr, &step, z.data(), s.data(), s.size(), tau, kappa, r, &W,
                             qz.data(), &scaling_ok, groups);
}

namespace {
// gap / -pcost (pcost < 0) or gap / dcost (dcost > 0), else +inf (ECOS's relative gap).
double relative_gap(double gap, double pcost, double dcost) {
  if (pcost < 0.0) return gap / (-pcost);
  if (dcost > 0.0) return gap / dcost;
  return kInf;
}
}  // namespace

IterateMetrics evaluate_iterate(const ScaledProblem& P, const DataNorms& norms, const HsdeResiduals& r,
                                const Eigen::VectorXd& x, const Eigen::VectorXd& y, double tau, double kappa) {
  IterateMetrics m;
  m.tau = tau;
  m.kappa = kappa;
  m.mu = (r.sz + tau * kappa) / (P.cones.degree() + 1);
  m.cx = P.c.dot(x);
  m.hzby = r.hz + P.b.dot(y);
  m.pcost = m.cx / tau;
  m.dcost = -m.hzby / tau;
  m.gap = r.sz / (tau * tau);
  m.relgap = relative_gap(m.gap, m.pcost, m.dcost);
  // Norms of the user-space iterate x^ = D x/tau, s^ = s/(E_G tau), y^ = E_A y/tau, z^ = E_G z/tau.
  const double nx = x.cwiseProduct(P.D).norm() / tau;
  const double ns = std::sqrt(r.s2) / tau;
  const double ny = y.size() ? y.cwiseProduct(P.EA).norm() / tau : 0.0;
  const double nz = std::sqrt(r.z2) / tau;
  const double py = unscaled_norm(r.ry, P.EA) / tau / std::max(1.0, norms.b + nx);
  const double pz = std::sqrt(r.rz2) / tau / std::max(1.0, norms.h + nx + ns);
  m.pres = std::max(py, pz);
  // Scaling-invariant products (x^ = D x~, r_d^ = D^-1 r~x; y^ = E_A y~, r_y^ = E_A^-1 r~y).
  m.bound_slack = (std::abs(x.dot(r.rx)) + (y.size() ? std::abs(y.dot(r.ry)) : 0.0)) / (tau * tau);
  m.dres = unscaled_norm(r.rx, P.D) / tau / std::max(1.0, norms.c + ny + nz);
  // Certificates: A'y + G'z = rx - c tau, A x = ry + b tau, G x + s = rz + h tau.
  m.pinf_res = kInf;
  if (m.hzby < 0.0) m.pinf_res = unscaled_norm(r.rx, -tau, P.c, P.D) / (-m.hzby);
  m.dinf_res = kInf;
  if (m.cx < 0.0) {
    const double ax = unscaled_norm(r.ry, tau, P.b, P.EA);
    const double gs = std::sqrt(r.gs2);
    m.dinf_res = std::max(ax, gs) / (-m.cx);
  }
  return m;
}

// Besides ECOS's rule (residuals relative to the iterate's norms, gap s'z), the primal and dual
// objectives must agree to the same tolerance: the residuals are divided by ||x^||, ||y^||, ||z^||, so
// an iterate whose y runs off along an (almost) null direction of A' (dependent equality rows) has a
// small relative dual residual while c'x and -b'y - h'z disagree; and s'z is 0 without cones.
// The objectives' distance includes what the residuals leave open (bound_slack): an iterate running off
// to infinity towards an unattained infimum (ECOS's inv_pos: x ~ 1e5) has relative residuals of 1e-9
// while its dual objective is no bound on the optimum to better than 1e-5.
bool meets_optimality(const IterateMetrics& m, double feastol, double abstol, double reltol) {
  if (!(m.pres <= feastol && m.dres <= feastol && (m.gap <= abstol || m.relgap <= reltol))) return false;
  const double objgap = std::abs(m.pcost - m.dcost) + m.bound_slack;
  return objgap <= abstol || objgap <= reltol * std::min(std::abs(m.pcost), std::abs(m.dcost));
}

Verdict check_termination(const IterateMetrics& m, double feastol, double abstol, double reltol) {
  if (meets_optimality(m, feastol, abstol, reltol)) return Verdict::Optimal;
  if (m.kappa > m.tau) {
    if (m.pinf_res <= feastol) return Verdict::PrimalInfeasible;
    if (m.dinf_res <= feastol) return Verdict::DualInfeasible;
  }
  return Verdict::Continue;
}

IterateMetrics user_space_metrics(const Problem& P, const Eigen::VectorXd& x, const Eigen::VectorXd& y,
                                  const Eigen::VectorXd& z, const Eigen::VectorXd& s) {
  IterateMetrics m;
  m.cx = P.c.dot(x);
  m.hzby = P.h.dot(z) + (P.num_equalities() > 0 ? P.b.dot(y) : 0.0);
  m.pcost = m.cx;
  m.dcost = -m.hzby;
  m.gap = s.dot(z);
  m.relgap = relative_gap(m.gap, m.pcost, m.dcost);
  const Eigen::VectorXd rp = P.num_equalities() > 0 ? Eigen::VectorXd(P.A * x - P.b) : Eigen::VectorXd();
  Eigen::VectorXd rd = P.G.transpose() * z + P.c;
  if (P.num_equalities() > 0) rd += P.A.transpose() * y;
  const double nx = x.norm(), ny = y.norm(), nz = z.norm(), ns = s.norm();
  const double py = rp.size() ? rp.norm() / std::max(1.0, P.b.norm() + nx) : 0.0;
  const double pz = (P.G * x + s - P.h).norm() / std::max(1.0, P.h.norm() + nx + ns);
  m.pres = std::max(py, pz);
  m.dres = rd.norm() / std::max(1.0, P.c.norm() + ny + nz);
  m.bound_slack = std::abs(x.dot(rd)) + (rp.size() ? std::abs(y.dot(rp)) : 0.0);
  m.pinf_res = m.dinf_res = kInf;
  return m;
}

}  // namespace scantwin::socp
