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
// so = s0 + alpha ds, written out), the residuals are those of the stepped values, and the NT scaling
// of the stepped point and the predictor's qz are taken chunk by chunk right after the chunk's rows
// (nt_scaling_chunk: the same values as the whole pass; scaling_ok false if it does not exist).
// Returns whether every stepped entry is finite (true without STEP).
// The rows of 4-cone groups (groups, optional: DenseGroups) go 4 rows per vector, their G values from
// the groups' dense lane-ordered copy: rz and every entry the pass writes have the values of the
// row-by-row code (G x per row is (0 + G_r,c0 x_c0) + G_r,c1 x_c1 either way, up to the sign of an exact
// zero), but the sums over rows (G'z and the six cone-row sums) are taken as 4 partial sums, one per
// vector lane, added up at the end (or when the groups' columns change): the same terms in another
// order (before 2026-12-13 one serial sum per quantity, ~12 cycles per row, the largest scalar loop of
// an iteration). hsde_residuals and the step's pass run the same code, so they agree bit for bit.
template <bool STEP>
SCANTWIN_SOCP_HOT bool residual_pass(const ScaledProblem& P, const Eigen::VectorXd& x, const Eigen::VectorXd& y,
                                     const double* zp, const double* sp, const ConeStep* st, double* zo, double* so,
                                     Eigen::Index m, double tau, double kappa, HsdeResiduals& r,
                                     NtScaling* W, double* qz, bool* scaling_ok, const DenseGroups* groups) {
  const Eigen::Index n = x.size();
  const auto& Gr = P.Gr;
  const auto* op = Gr.outerIndexPtr();
  const auto* ip = Gr.innerIndexPtr();
  const double* vp = Gr.valuePtr();
  const double* xp = x.data();
  const double* hp = P.h.data();
  r.rx.setZero(n);
  double* gz = r.rx.data();
  if (r.rz.size() != m) throw std::logic_error("hsde_residuals: r.rz must have m entries");
  double* rzp = r.rz.data();
  double sz = 0, hz = 0, s2 = 0, z2 = 0, rz2 = 0, gs2 = 0;
  // Row by row: the G'z sums of the two most recently used columns are held in registers (c0, c1:
  // their running values, loaded when a column is taken in and stored back when it is put out), not
  // updated in memory per row (through memory every row's update waited for the previous row's store).
  int c0 = -1, c1 = -1;
  double g0 = 0.0, g1 = 0.0;
  auto add_gz = [&](int c, double v) SCANTWIN_SOCP_HOT {
    if (c == c0) {
      g0 += v;
    } else if (c == c1) {
      g1 += v;
    } else {  // put out the older column (c1), take c in as the newest
      if (c1 >= 0) gz[c1] = g1;
      c1 = c0;
      g1 = g0;
      c0 = c;
      g0 = gz[c] + v;
    }
  };
  auto put_out_columns = [&]() SCANTWIN_SOCP_HOT {
    if (c1 >= 0) gz[c1] = g1;
    if (c0 >= 0) gz[c0] = g0;
    c0 = c1 = -1;
  };
  // Rows i0 .. i1 - 1 of one block (an orthant row or a cone), whose rows share the scale E_G = eg.
  bool bad = false;
  auto rows = [&](Eigen::Index i0, Eigen::Index i1, double eg, double ie) SCANTWIN_SOCP_HOT {
    for (Eigen::Index i = i0; i < i1; ++i) {
      double gx = 0.0, zi, si;
      if (STEP) {  // the arithmetic of the step pass it replaces (z + alpha dz, s + alpha ds)
        zi = st->z0[i] + st->alpha * st->dz[i];
        si = st->s0[i] + st->alpha * st->ds[i];
        zo[i] = zi;
        so[i] = si;
        bad |= (zi - zi != 0.0) | (si - si != 0.0);  // x - x is NaN exactly for infinite or NaN x
      } else {
        zi = zp[i];
        si = sp[i];
      }
      for (auto k = op[i]; k < op[i + 1]; ++k) {
        gx += vp[k] * xp[ip[k]];
        add_gz(ip[k], vp[k] * zi);
      }
      const double rzi = gx + (si - tau * hp[i]);
      rzp[i] = rzi;
      const double se = si * ie, ze = zi * eg, re = rzi * ie, ge = (rzi + tau * hp[i]) * ie;
      sz += si * zi;
      hz += hp[i] * zi;
      s2 += se * se;
      z2 += ze * ze;
      rz2 += re * re;
      gs2 += ge * ge;
    }
  };
  // 4 rows per vector: the lane sums, and the G'z lane sums of the group columns vc0, vc1.
  const Lane4 zero = {0.0, 0.0, 0.0, 0.0};
  Lane4 lsz = zero, lhz = zero, ls2 = zero, lz2 = zero, lrz2 = zero, lgs2 = zero, lbad = zero;
  Lane4 lg0 = zero, lg1 = zero;
  int vc0 = -1, vc1 = -1;
  auto put_out_lanes = [&]() SCANTWIN_SOCP_HOT {
    if (vc0 >= 0) {
      gz[vc0] += lane_sum(lg0);
      gz[vc1] += lane_sum(lg1);
    }
    vc0 = vc1 = -1;
    lg0 = lg1 = zero;
  };
  const int l = P.cones.num_nonneg;
  const double alpha = STEP ? st->alpha : 0.0;
  const Lane4 tau4 = {tau, tau, tau, tau}, alpha4 = {alpha, alpha, alpha, alpha};
  // The 12 rows of the group at cones j .. j + 3 on columns a < b with values G (24, lane order), as 3
  // vectors of 4 consecutive rows.
  auto group = [&](int j, int a, int b, const double* G) SCANTWIN_SOCP_HOT {
    const Eigen::Index r0 = P.cones.soc_offsets[j];
    if (a != vc0 || b != vc1) {
      put_out_lanes();
      vc0 = a;
      vc1 = b;
    }
    const Lane4 x0 = {xp[a], xp[a], xp[a], xp[a]}, x1 = {xp[b], xp[b], xp[b], xp[b]};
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
    kernels::load4(P.EGb.data() + l + j, e4);
    kernels::load4(P.EGb_inv.data() + l + j, i4);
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
        kernels::load4(st->z0 + i, z0);
        kernels::load4(st->dz + i, dz);
        kernels::load4(st->s0 + i, s0);
        kernels::load4(st->ds + i, ds);
        zi = z0 + alpha4 * dz;
        si = s0 + alpha4 * ds;
        kernels::store4(zi, zo + i);
        kernels::store4(si, so + i);
        lbad += (zi - zi) + (si - si);  // stays 0 exactly while every entry is finite
      } else {
        kernels::load4(zp + i, zi);
        kernels::load4(sp + i, si);
      }
      kernels::load4(hp + i, hi);
      const Lane4 gx = (zero + va * x0) + vb * x1;  // the row loop's sum, columns ascending
      const Lane4 rzi = gx + (si - tau4 * hi);
      kernels::store4(rzi, rzp + i);
      const Lane4 se = si * ie[t], ze = zi * eg[t], re = rzi * ie[t], ge = (rzi + tau4 * hi) * ie[t];
      lsz += si * zi;
      lhz += hi * zi;
      ls2 += se * se;
      lz2 += ze * ze;
      lrz2 += re * re;
      lgs2 += ge * ge;
      lg0 += va * zi;
      lg1 += vb * zi;
    }
  };
  // Cones from jnext up to (at least) j1: groups where they are, else row by row (each mode puts out
  // the other's G'z sums first, so that every column's sum lives in one place at a time). A group may
  // end past j1 (its rows are then done before the next chunk's scaling needs them).
  const std::vector<DenseGroups::Run>* runs = groups ? &groups->runs : nullptr;
  size_t run = 0;
  int gi = 0, jnext = 0;
  auto cones = [&](int j1) SCANTWIN_SOCP_HOT {
    while (jnext < j1) {
      const int j = jnext;
      while (runs && run < runs->size() && (*runs)[run].soc0 + 4 * (*runs)[run].ngroups <= j) {
        ++run;
        gi = 0;
      }
      if (runs && run < runs->size() && (*runs)[run].soc0 + 4 * gi == j) {
        const DenseGroups::Run& R = (*runs)[run];
        put_out_columns();
        group(j, R.c0, R.c1, groups->values + R.gval0 + 24 * gi);
        if (++gi == R.ngroups) {
          ++run;
          gi = 0;
        }
        jnext += 4;
        continue;
      }
      put_out_lanes();
      rows(P.cones.soc_offsets[j], P.cones.soc_offsets[j] + P.cones.soc_dims[j], P.EGb[l + j], P.EGb_inv[l + j]);
      ++jnext;
    }
  };
  const ConeLayout& K = P.cones;
  for (int i = 0; i < l; ++i) rows(i, i + 1, P.EGb[i], P.EGb_inv[i]);
  if (!STEP) {
    cones(K.num_soc());
  } else {
    // Chunks of cones small enough that their s, z, rz are still in cache for the scaling.
    constexpr int kChunk = 1024;
    prepare_nt_scaling(K, *W);
    bool ok = nt_scaling_chunk(K, so, zo, *W, rzp, qz, 0, 0, true);
    for (int j0 = 0; j0 < K.num_soc(); j0 += kChunk) {
      const int j1 = std::min(K.num_soc(), j0 + kChunk);
      cones(j1);
      if (ok) ok = nt_scaling_chunk(K, so, zo, *W, rzp, qz, j0, j1, false);
    }
    *scaling_ok = ok;
  }
  put_out_columns();
  put_out_lanes();
  bad |= !(lbad[0] == 0.0 && lbad[1] == 0.0 && lbad[2] == 0.0 && lbad[3] == 0.0);
  sz += lane_sum(lsz);
  hz += lane_sum(lhz);
  s2 += lane_sum(ls2);
  z2 += lane_sum(lz2);
  rz2 += lane_sum(lrz2);
  gs2 += lane_sum(lgs2);
  r.rx += tau * P.c;
  if (P.A.rows() > 0) r.rx += P.A.transpose() * y;
  r.ry = P.A * x - tau * P.b;
  r.sz = sz;
  r.hz = hz;
  r.s2 = s2;
  r.z2 = z2;
  r.rz2 = rz2;
  r.gs2 = gs2;
  r.rt = kappa + P.c.dot(x) + P.b.dot(y) + hz;
  return !bad;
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
  if (m.pcost < 0.0)
    m.relgap = m.gap / (-m.pcost);
  else if (m.dcost > 0.0)
    m.relgap = m.gap / m.dcost;
  else
    m.relgap = kInf;
  // Norms of the user-space iterate x^ = D x/tau, s^ = s/(E_G tau), y^ = E_A y/tau, z^ = E_G z/tau.
  const double nx = x.cwiseProduct(P.D).norm() / tau;
  const double ns = std::sqrt(r.s2) / tau;
  const double ny = y.size() ? y.cwiseProduct(P.EA).norm() / tau : 0.0;
  const double nz = std::sqrt(r.z2) / tau;
  const double py = unscaled_norm(r.ry, P.EA) / tau / std::max(1.0, norms.b + nx);
  const double pz = std::sqrt(r.rz2) / tau / std::max(1.0, norms.h + nx + ns);
  m.pres = std::max(py, pz);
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

bool meets_optimality(const IterateMetrics& m, double feastol, double abstol, double reltol) {
  return m.pres <= feastol && m.dres <= feastol && (m.gap <= abstol || m.relgap <= reltol);
}

Verdict check_termination(const IterateMetrics& m, double feastol, double abstol, double reltol) {
  if (meets_optimality(m, feastol, abstol, reltol)) return Verdict::Optimal;
  if (m.kappa > m.tau) {
    if (m.pinf_res <= feastol) return Verdict::PrimalInfeasible;
    if (m.dinf_res <= feastol) return Verdict::DualInfeasible;
  }
  return Verdict::Continue;
}

}  // namespace scantwin::socp
