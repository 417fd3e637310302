#include "designer/socp/termination.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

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
// One pass over the rows of G: rz = G x + s - tau h (each row's sum over its columns ascending), G'z
// (each column's sum over the rows ascending) and the cone-row sums. Same order of operations as
// G x and G'z by Eigen's column-major sparse products, so the same results. With STEP, each row's z
// and s are first stepped (zo = z0 + alpha dz, so = s0 + alpha ds, written out), the residuals are
// those of the stepped values, and the NT scaling of the stepped point and the predictor's qz are
// taken chunk by chunk right after the chunk's rows (nt_scaling_chunk: the same values as the whole
// pass; scaling_ok false if it does not exist). Returns whether every stepped entry is finite (true
// without STEP).
template <bool STEP>
SCANTWIN_SOCP_HOT bool residual_pass(const ScaledProblem& P, const Eigen::VectorXd& x, const Eigen::VectorXd& y,
                                     const double* zp, const double* sp, const ConeStep* st, double* zo, double* so,
                                     Eigen::Index m, double tau, double kappa, HsdeResiduals& r,
                                     NtScaling* W = nullptr, double* qz = nullptr, bool* scaling_ok = nullptr) {
  const Eigen::Index n = x.size();
  const auto& Gr = P.Gr;
  const auto* op = Gr.outerIndexPtr();
  const auto* ip = Gr.innerIndexPtr();
  const double* vp = Gr.valuePtr();
  const double* xp = x.data();
  r.rx.setZero(n);
  double* gz = r.rx.data();
  if (r.rz.size() != m) throw std::logic_error("hsde_residuals: r.rz must have m entries");
  double sz = 0, hz = 0, s2 = 0, z2 = 0, rz2 = 0, gs2 = 0;
  // The G'z sums of the two most recently used columns are held in registers (c0, c1: their running
  // values, loaded when a column is taken in and stored back when it is put out), not updated in
  // memory per row: through memory every row's update waited for the previous row's store (~8 cycles
  // per row, most of this pass). Each sum still takes its terms one by one in row order, so the results
  // are the same bits. CCP rows touch the same two columns row after row.
  int c0 = -1, c1 = -1;
  double g0 = 0.0, g1 = 0.0;
  auto add_gz = [&](int c, double v) {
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
  // Rows i0 .. i1 - 1 of one block (an orthant row or a cone), whose rows share the scale E_G = eg.
  bool bad = false;
  auto rows = [&](Eigen::Index i0, Eigen::Index i1, double eg, double ie) {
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
      const double rzi = gx + (si - tau * P.h[i]);
      r.rz[i] = rzi;
      const double se = si * ie, ze = zi * eg, re = rzi * ie, ge = (rzi + tau * P.h[i]) * ie;
      sz += si * zi;
      hz += P.h[i] * zi;
      s2 += se * se;
      z2 += ze * ze;
      rz2 += re * re;
      gs2 += ge * ge;
    }
  };
  const ConeLayout& K = P.cones;
  const int l = K.num_nonneg;
  for (int i = 0; i < l; ++i) rows(i, i + 1, P.EGb[i], P.EGb_inv[i]);
  if (!STEP) {
    for (int j = 0; j < K.num_soc(); ++j)
      rows(K.soc_offsets[j], K.soc_offsets[j] + K.soc_dims[j], P.EGb[l + j], P.EGb_inv[l + j]);
  } else {
    // Chunks of cones small enough that their s, z, rz are still in cache for the scaling.
    constexpr int kChunk = 1024;
    prepare_nt_scaling(K, *W);
    bool ok = nt_scaling_chunk(K, so, zo, *W, r.rz.data(), qz, 0, 0, true);
    for (int j0 = 0; j0 < K.num_soc(); j0 += kChunk) {
      const int j1 = std::min(K.num_soc(), j0 + kChunk);
      for (int j = j0; j < j1; ++j)
        rows(K.soc_offsets[j], K.soc_offsets[j] + K.soc_dims[j], P.EGb[l + j], P.EGb_inv[l + j]);
      if (ok) ok = nt_scaling_chunk(K, so, zo, *W, r.rz.data(), qz, j0, j1, false);
    }
    *scaling_ok = ok;
  }
  if (c1 >= 0) gz[c1] = g1;
  if (c0 >= 0) gz[c0] = g0;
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
                    const VecIn& s, double tau, double kappa, HsdeResiduals& r) {
  if (z.size() != s.size()) throw std::logic_error("hsde_residuals: z and s must have m entries");
  residual_pass<false>(P, x, y, z.data(), s.data(), nullptr, nullptr, nullptr, s.size(), tau, kappa, r);
}

bool step_residuals_and_scaling(const ScaledProblem& P, const Eigen::VectorXd& x, const Eigen::VectorXd& y,
                                const ConeStep& step, VecOut z, VecOut s, double tau, double kappa, HsdeResiduals& r,
                                NtScaling& W, VecOut qz, bool& scaling_ok) {
  if (z.size() != s.size() || qz.size() != s.size())
    throw std::logic_error("step_residuals_and_scaling: z, s and qz must have m entries");
  return residual_pass<true>(P, x, y, nullptr, nullptr, &step, z.data(), s.data(), s.size(), tau, kappa, r, &W,
                             qz.data(), &scaling_ok);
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
