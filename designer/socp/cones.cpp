#include "designer/socp/cones.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <new>
#include <stdexcept>

#include "designer/socp/cone_kernels.h"
#include "designer/socp/target.h"

namespace scantwin::socp {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();

using kernels::apply_wbar;
using kernels::soc_residual;
}  // namespace

ConeLayout::ConeLayout(int l, std::vector<int> dims) : num_nonneg(l), soc_dims(std::move(dims)) {
  if (l < 0) throw std::invalid_argument("ConeLayout: negative orthant dimension");
  int row = l;
  soc_offsets.reserve(soc_dims.size());
  for (int q : soc_dims) {
    if (q < 1) throw std::invalid_argument("ConeLayout: second-order cone of dimension < 1");
    soc_offsets.push_back(row);
    row += q;
  }
  num_rows = row;
}

void NtScaling::resize(const ConeLayout& K) {
  if (K.num_nonneg == l_ && K.num_rows == m_ && K.num_soc() == soc_) return;
  l_ = K.num_nonneg;
  m_ = K.num_rows;
  soc_ = K.num_soc();
  const size_t J = static_cast<size_t>(soc_), mq = static_cast<size_t>(m_ - l_), m = static_cast<size_t>(m_);
  store_.assign(3 * J + mq + m, 0.0);
  double* p = store_.data();
  new (&eta) Vec(p, soc_);
  new (&inv_eta) Vec(p + J, soc_);
  new (&inv_1pa) Vec(p + 2 * J, soc_);
  new (&wbar) Vec(p + 3 * J, m_ - l_);
  new (&lambda) Vec(p + 3 * J + mq, m_);
}

void set_identity_scaling(const ConeLayout& K, NtScaling& W) {
  W.resize(K);
  W.orth_w = Eigen::VectorXd::Ones(K.num_nonneg);
  W.eta.setConstant(1.0);
  W.inv_eta.setConstant(1.0);
  W.inv_1pa.setConstant(0.5);
  W.wbar.setZero();
  for (int j = 0; j < K.num_soc(); ++j) W.wbar[K.soc_offsets[j] - K.num_nonneg] = 1.0;
  W.lambda.setZero();
}

namespace {
// NT scaling of SOC block j (rows at s, z; wbar at offset wo): false if s or z is not strictly inside.
template <int Q>
inline bool nt_block(const double* sp, const double* zp, int qr, NtScaling& W, int j, int wo, double* lam,
                     const double* rz, double* qz) {
  const int q = Q > 0 ? Q : qr;
  const double sres = soc_residual(sp, q), zres = soc_residual(zp, q);
  if (!(sres > 0.0) || !(zres > 0.0) || !(sp[0] > 0.0) || !(zp[0] > 0.0)) return false;
  const double snorm = std::sqrt(sres), znorm = std::sqrt(zres);
  double sz = 0.0;  // sbar' zbar
  for (int i = 0; i < q; ++i) sz += sp[i] * zp[i];
  sz /= (snorm * znorm);
  const double gamma = std::sqrt(0.5 * (1.0 + sz));
  double* w = W.wbar.data() + wo;
  // wbar = (sbar + J zbar) / (2 gamma); its first entry is then set to a = sqrt(1 + ||q||^2) so that
  // wbar' J wbar = 1 holds to rounding (a >= 1 always).
  double qn2 = 0.0;
  for (int i = 1; i < q; ++i) {
    const double wi = (sp[i] / snorm - zp[i] / znorm) / (2.0 * gamma);
    w[i] = wi;
    qn2 += wi * wi;
  }
  const double a = std::sqrt(1.0 + qn2);
  w[0] = a;
  const double eta = std::sqrt(snorm / znorm), inv_1pa = 1.0 / (1.0 + a);
  W.eta[j] = eta;
  W.inv_eta[j] = 1.0 / eta;
  W.inv_1pa[j] = inv_1pa;
  apply_wbar(w, q, eta, +1.0, inv_1pa, zp, lam);
  if (qz) {  // the predictor's qz = W lambda - rz
    apply_wbar(w, q, eta, +1.0, inv_1pa, lam, qz);
    for (int i = 0; i < q; ++i) qz[i] = qz[i] - rz[i];
  }
  return true;
}
// nt_block<3> for the 4 consecutive 3-dim cones j .. j + 3 (rows at s, z; wbar at wo), one vector lane per
// cone (kernels::Cones4): 7 square roots and 9 divisions per cone, 4 cones per instruction. Same
// arithmetic per cone as nt_block<3> (bit-identical).
SCANTWIN_SOCP_HOT inline bool nt_block4(const double* sp, const double* zp, NtScaling& W, int j, int wo, double* lam,
                                        const double* rz, double* qz) {
  using kernels::Cones4;
  using kernels::Lane4;
  // Component i of the 4 cones (rows p + i, p + 3 + i, ...).
  Cones4 s{}, z{};
  kernels::load_cones4(sp, s);
  kernels::load_cones4(zp, z);
  // soc_residual: (u0 - ||u1||)(u0 + ||u1||).
  Lane4 sn1, zn1;
  kernels::sqrt4(s.v[1] * s.v[1] + s.v[2] * s.v[2], sn1);
  kernels::sqrt4(z.v[1] * z.v[1] + z.v[2] * z.v[2], zn1);
  const Lane4 sres = (s.v[0] - sn1) * (s.v[0] + sn1), zres = (z.v[0] - zn1) * (z.v[0] + zn1);
  if (!kernels::all4((sres > 0.0) & (zres > 0.0) & (s.v[0] > 0.0) & (z.v[0] > 0.0))) return false;
  Lane4 snorm, znorm, gamma;
  kernels::sqrt4(sres, snorm);
  kernels::sqrt4(zres, znorm);
  Lane4 sz = s.v[0] * z.v[0] + s.v[1] * z.v[1] + s.v[2] * z.v[2];
  sz /= (snorm * znorm);
  kernels::sqrt4(0.5 * (1.0 + sz), gamma);
  Cones4 w;
  w.v[1] = (s.v[1] / snorm - z.v[1] / znorm) / (2.0 * gamma);
  w.v[2] = (s.v[2] / snorm - z.v[2] / znorm) / (2.0 * gamma);
  kernels::sqrt4(1.0 + (w.v[1] * w.v[1] + w.v[2] * w.v[2]), w.v[0]);
  kernels::store_cones4(w, W.wbar.data() + wo);
  Lane4 eta;
  kernels::sqrt4(snorm / znorm, eta);
  const Lane4 inv_1pa = 1.0 / (1.0 + w.v[0]);
  kernels::store4(eta, W.eta.data() + j);
  kernels::store4(1.0 / eta, W.inv_eta.data() + j);
  kernels::store4(inv_1pa, W.inv_1pa.data() + j);
  Cones4 l4;
  kernels::apply_wbar4(w, eta, +1.0, inv_1pa, z, l4);
  kernels::store_cones4(l4, lam);
  if (qz) {  // the predictor's qz = W lambda - rz
    Cones4 wl{}, r{};
    kernels::apply_wbar4(w, eta, +1.0, inv_1pa, l4, wl);
    kernels::load_cones4(rz, r);
    for (int i = 0; i < 3; ++i) wl.v[i] = wl.v[i] - r.v[i];
    kernels::store_cones4(wl, qz);
  }
  return true;
}

// True if cones j .. j + 3 all have dimension 3 (then their rows are contiguous).
inline bool four_3dim(const ConeLayout& K, int j) {
  return j + 4 <= K.num_soc() && K.soc_dims[j] == 3 && K.soc_dims[j + 1] == 3 && K.soc_dims[j + 2] == 3 &&
         K.soc_dims[j + 3] == 3;
}
}  // namespace

void prepare_nt_scaling(const ConeLayout& K, NtScaling& W) {
  W.orth_w.resize(K.num_nonneg);
  W.resize(K);
}

// The orthant rows (if orthant) and cones [j0, j1) of compute_nt_scaling(_and_affine_rhs); with qz the
// predictor's right-hand side qz = W lambda - rz (rc = -lambda o lambda, so u = lambda \\ rc = -lambda
// exactly and qz = -rz - W u). Every cone's values are the same whatever the chunks (nt_block4 does
// nt_block<3>'s arithmetic per lane).
SCANTWIN_SOCP_HOT
bool nt_scaling_chunk(const ConeLayout& K, const double* s, const double* z, NtScaling& W, const double* rz,
                      double* qz, int j0, int j1, bool orthant) {
  const int l = K.num_nonneg;
  bool finite = true;
  if (orthant) {
    for (int i = 0; i < l; ++i) {
      if (!(s[i] > 0.0) || !(z[i] > 0.0)) return false;
      W.orth_w[i] = std::sqrt(s[i] / z[i]);
      W.lambda[i] = std::sqrt(s[i] * z[i]);
      if (qz) qz[i] = W.orth_w[i] * W.lambda[i] - rz[i];
    }
    finite = W.lambda.head(l).allFinite();
  }
  for (int j = j0; j < j1; ++j) {
    const int q = K.soc_dims[j], o = K.soc_offsets[j];
    const double* rzo = qz ? rz + o : nullptr;
    double* qzo = qz ? qz + o : nullptr;
    if (j + 4 <= j1 && four_3dim(K, j)) {
      if (!nt_block4(s + o, z + o, W, j, o - l, W.lambda.data() + o, rzo, qzo)) return false;
      j += 3;
      continue;
    }
    const bool ok = q == 3 ? nt_block<3>(s + o, z + o, 3, W, j, o - l, W.lambda.data() + o, rzo, qzo)
                           : nt_block<0>(s + o, z + o, q, W, j, o - l, W.lambda.data() + o, rzo, qzo);
    if (!ok) return false;
  }
  if (j1 > j0) {
    const int r0 = K.soc_offsets[j0], r1 = K.soc_offsets[j1 - 1] + K.soc_dims[j1 - 1];
    finite = finite && W.lambda.segment(r0, r1 - r0).allFinite();
  }
  return finite;
}

namespace {
SCANTWIN_SOCP_HOT
bool nt_scaling_pass(const ConeLayout& K, const VecIn& s, const VecIn& z, NtScaling& W, const double* rz, double* qz) {
  prepare_nt_scaling(K, W);
  return nt_scaling_chunk(K, s.data(), z.data(), W, rz, qz, 0, K.num_soc(), true);
}
}  // namespace

bool compute_nt_scaling(const ConeLayout& K, const VecIn& s, const VecIn& z, NtScaling& W) {
  return nt_scaling_pass(K, s, z, W, nullptr, nullptr);
}

bool compute_nt_scaling_and_affine_rhs(const ConeLayout& K, const VecIn& s, const VecIn& z, const VecIn& rz,
                                       NtScaling& W, VecOut qz) {
  if (rz.size() != K.num_rows || qz.size() != K.num_rows)
    throw std::logic_error("compute_nt_scaling_and_affine_rhs: rz and qz must have m entries");
  return nt_scaling_pass(K, s, z, W, rz.data(), qz.data());
}

namespace {
// out = W u into m entries at out (apply_w).
SCANTWIN_SOCP_HOT
void apply_w_into(const ConeLayout& K, const NtScaling& W, const double* u, double* out) {
  const int l = K.num_nonneg;
  for (int i = 0; i < l; ++i) out[i] = W.orth_w[i] * u[i];
  for (int j = 0; j < K.num_soc(); ++j) {
    const int o = K.soc_offsets[j];
    if (four_3dim(K, j)) {  // 4 cones in vector lanes, same operations
      kernels::Cones4 w{}, v{};
      kernels::Lane4 eta{}, i1{};
      kernels::load_cones4(W.wbar.data() + (o - l), w);
      kernels::load4(W.eta.data() + j, eta);
      kernels::load4(W.inv_1pa.data() + j, i1);
      kernels::load_cones4(u + o, v);
      kernels::apply_wbar4(w, eta, +1.0, i1, v, v);
      kernels::store_cones4(v, out + o);
      j += 3;
      continue;
    }
    apply_wbar(W.wbar.data() + (o - l), K.soc_dims[j], W.eta[j], +1.0, W.inv_1pa[j], u + o, out + o);
  }
}
}  // namespace

void apply_w(const ConeLayout& K, const NtScaling& W, const Eigen::VectorXd& u, Eigen::VectorXd& out) {
  out.resize(K.num_rows);
  apply_w_into(K, W, u.data(), out.data());
}

void apply_winv(const ConeLayout& K, const NtScaling& W, const Eigen::VectorXd& u, Eigen::VectorXd& out) {
  out.resize(K.num_rows);
  const int l = K.num_nonneg;
  for (int i = 0; i < l; ++i) out[i] = u[i] / W.orth_w[i];
  for (int j = 0; j < K.num_soc(); ++j) {
    const int o = K.soc_offsets[j];
    apply_wbar(W.wbar.data() + (o - l), K.soc_dims[j], W.inv_eta[j], -1.0, W.inv_1pa[j], u.data() + o,
               out.data() + o);
  }
}

void apply_w2(const ConeLayout& K, const NtScaling& W, const Eigen::VectorXd& u, Eigen::VectorXd& out) {
  // Two passes of W (blockwise, in place): more accurate than the one-pass 2 wbar wbar' - J form for
  // ill-conditioned blocks; this is the operator of the unreduced KKT system that refinement targets.
  out.resize(K.num_rows);
  const int l = K.num_nonneg;
  for (int i = 0; i < l; ++i) out[i] = u[i] * W.orth_w[i] * W.orth_w[i];
  for (int j = 0; j < K.num_soc(); ++j) {
    const int o = K.soc_offsets[j], q = K.soc_dims[j];
    const double* w = W.wbar.data() + (o - l);
    apply_wbar(w, q, W.eta[j], 1.0, W.inv_1pa[j], u.data() + o, out.data() + o);
    apply_wbar(w, q, W.eta[j], 1.0, W.inv_1pa[j], out.data() + o, out.data() + o);
  }
}

void apply_winv2(const ConeLayout& K, const NtScaling& W, const Eigen::VectorXd& u, Eigen::VectorXd& out) {
  out.resize(K.num_rows);
  const int l = K.num_nonneg;
  for (int i = 0; i < l; ++i) out[i] = u[i] / (W.orth_w[i] * W.orth_w[i]);  // l is small (linear rows)
  for (int j = 0; j < K.num_soc(); ++j) {
    const int o = K.soc_offsets[j], q = K.soc_dims[j];
    const double* w = W.wbar.data() + (o - l);
    apply_wbar(w, q, W.inv_eta[j], -1.0, W.inv_1pa[j], u.data() + o, out.data() + o);
    apply_wbar(w, q, W.inv_eta[j], -1.0, W.inv_1pa[j], out.data() + o, out.data() + o);
  }
}

namespace {
// Per-cone bodies of the fused kernels below, compiled for Q = 3 (the CCP shape, fully unrolled) and
// for a run-time dimension (Q = 0). Max cone dimension handled on the stack: kStackDim, else scratch.
constexpr int kStackDim = 8;

template <int Q>
inline void w2_block(const double* w, int qr, double eta, double inv_1pa, const double* dz, const double* rz,
                     double* g, double* scratch, double& e) {
  const int q = Q > 0 ? Q : qr;
  double b[Q > 0 ? Q : kStackDim];
  double* bp = (Q > 0 || q <= kStackDim) ? b : scratch;
  apply_wbar(w, q, eta, 1.0, inv_1pa, dz, bp);
  apply_wbar(w, q, eta, 1.0, inv_1pa, bp, bp);
  for (int i = 0; i < q; ++i) {
    g[i] = rz[i] - (-bp[i] + g[i]);
    e = std::max(e, std::abs(g[i]));
  }
}

int max_soc_dim(const ConeLayout& K) {
  int most = 0;
  for (int q : K.soc_dims) most = std::max(most, q);
  return most;
}
}  // namespace

SCANTWIN_SOCP_HOT
double kkt_z_residual(const ConeLayout& K, const NtScaling& W, const VecIn& dz, const VecIn& rz, VecOut gdx_res) {
  const int l = K.num_nonneg;
  double e = 0.0;
  double* g = gdx_res.data();
  for (int i = 0; i < l; ++i) {
    const double w2 = dz[i] * W.orth_w[i] * W.orth_w[i];
    g[i] = rz[i] - (-w2 + g[i]);
    e = std::max(e, std::abs(g[i]));
  }
  std::vector<double> scratch;
  for (int j = 0; j < K.num_soc(); ++j) {
    const int o = K.soc_offsets[j], q = K.soc_dims[j];
    const double* w = W.wbar.data() + (o - l);
    if (q == 3) {
      w2_block<3>(w, 3, W.eta[j], W.inv_1pa[j], dz.data() + o, rz.data() + o, g + o, nullptr, e);
    } else {
      if (q > kStackDim && scratch.empty()) scratch.resize(max_soc_dim(K));
      w2_block<0>(w, q, W.eta[j], W.inv_1pa[j], dz.data() + o, rz.data() + o, g + o, scratch.data(), e);
    }
  }
  return std::isfinite(e) ? e : kInf;
}

void jordan_product(const ConeLayout& K, const Eigen::VectorXd& u, const Eigen::VectorXd& v, Eigen::VectorXd& out) {
  out.resize(K.num_rows);
  for (int i = 0; i < K.num_nonneg; ++i) out[i] = u[i] * v[i];
  for (int j = 0; j < K.num_soc(); ++j) {
    const int q = K.soc_dims[j], o = K.soc_offsets[j];
    double uv = 0.0;
    for (int i = 0; i < q; ++i) uv += u[o + i] * v[o + i];
    for (int i = 1; i < q; ++i) out[o + i] = u[o] * v[o + i] + v[o] * u[o + i];
    out[o] = uv;
  }
}

void jordan_division(const ConeLayout& K, const Eigen::VectorXd& lambda, const Eigen::VectorXd& r,
                     Eigen::VectorXd& out) {
  out.resize(K.num_rows);
  for (int i = 0; i < K.num_nonneg; ++i) out[i] = r[i] / lambda[i];
  for (int j = 0; j < K.num_soc(); ++j) {
    const int q = K.soc_dims[j], o = K.soc_offsets[j];
    const double* L = lambda.data() + o;
    const double* R = r.data() + o;
    const double rho = soc_residual(L, q);
    double l1r1 = 0.0;
    for (int i = 1; i < q; ++i) l1r1 += L[i] * R[i];
    const double x0 = (L[0] * R[0] - l1r1) / rho;
    out[o] = x0;
    for (int i = 1; i < q; ++i) out[o + i] = (R[i] - x0 * L[i]) / L[0];
  }
}

void add_identity(const ConeLayout& K, double alpha, VecOut u) {
  for (int i = 0; i < K.num_nonneg; ++i) u[i] += alpha;
  for (int o : K.soc_offsets) u[o] += alpha;
}

double identity_dot(const ConeLayout& K, const VecIn& u) {
  double t = 0.0;
  for (int i = 0; i < K.num_nonneg; ++i) t += u[i];
  for (int o : K.soc_offsets) t += u[o];
  return t;
}

double min_cone_margin(const ConeLayout& K, const VecIn& u) {
  double m = kInf;
  for (int i = 0; i < K.num_nonneg; ++i) m = std::min(m, u[i]);
  for (int j = 0; j < K.num_soc(); ++j) {
    const int q = K.soc_dims[j], o = K.soc_offsets[j];
    double n2 = 0.0;
    for (int i = 1; i < q; ++i) n2 += u[o + i] * u[o + i];
    m = std::min(m, u[o] - std::sqrt(n2));
  }
  return m;
}

namespace {
// soc_max_step with c = soc_residual(u, q) given (shared when several directions are tested from u).
inline double soc_max_step_c(const double* u, const double* d, int q, double c) {
  // f(t) = (u0 + t d0)^2 - ||u1 + t d1||^2 = a t^2 + 2 b t + c, c > 0; first positive root, and also
  // the linear condition u0 + t d0 >= 0 (covers q = 1 and the pass through the apex).
  double a = d[0] * d[0], b = u[0] * d[0];
  for (int i = 1; i < q; ++i) {
    a -= d[i] * d[i];
    b -= u[i] * d[i];
  }
  double t = kInf;
  if (d[0] < 0.0) t = -u[0] / d[0];
  if (q == 1) return t;
  if (!(c > 0.0)) return 0.0;
  const double disc = b * b - a * c;
  if (a == 0.0) {
    if (b < 0.0) t = std::min(t, -c / (2.0 * b));
    return t;
  }
  if (disc < 0.0) return t;  // no real root: f > 0 everywhere (a > 0)
  const double sq = std::sqrt(disc);
  // Stable roots of a t^2 + 2 b t + c: r1 = -(b + sign(b) sq)/a, r2 = c / (a r1).
  const double qq = -(b + (b >= 0.0 ? sq : -sq));
  double roots[2] = {qq / a, qq != 0.0 ? c / qq : kInf};
  for (double r : roots)
    if (r > 0.0) t = std::min(t, r);
  return t;
}
}  // namespace

double soc_max_step(const double* u, const double* d, int q) {
  return soc_max_step_c(u, d, q, soc_residual(u, q));
}

double max_step(const ConeLayout& K, const Eigen::VectorXd& u, const Eigen::VectorXd& d) {
  double t = kInf;
  for (int i = 0; i < K.num_nonneg; ++i)
    if (d[i] < 0.0) t = std::min(t, -u[i] / d[i]);
  for (int j = 0; j < K.num_soc(); ++j) {
    const int o = K.soc_offsets[j];
    t = std::min(t, soc_max_step(u.data() + o, d.data() + o, K.soc_dims[j]));
  }
  return t;
}

namespace {
// Per-cone bodies of corrector_rhs_z / finish_direction, compiled for Q = 3 (unrolled) and
// a run-time dimension (Q = 0, q <= kStackDim on the stack, else scratch).
template <int Q>
inline void jordan_solve_block(const double* L, const double* R, int q, double* U) {
  const double rho = soc_residual(L, q);
  double l1r1 = 0.0;
  for (int i = 1; i < q; ++i) l1r1 += L[i] * R[i];
  const double x0 = (L[0] * R[0] - l1r1) / rho;
  U[0] = x0;
  for (int i = 1; i < q; ++i) U[i] = (R[i] - x0 * L[i]) / L[0];
}

template <int Q>
inline void corrector_block(const double* w, int qr, double eta, double inv_1pa, const double* L, const double* A,
                            const double* B, double sm, const double* rz, double factor, double* U_out, double* qz,
                            double* scratch) {
  const int q = Q > 0 ? Q : qr;
  double rcb[Q > 0 ? Q : kStackDim], wb[Q > 0 ? Q : kStackDim], ub[Q > 0 ? Q : 1];
  double* rc = (Q > 0 || q <= kStackDim) ? rcb : scratch;
  double* bp = (Q > 0 || q <= kStackDim) ? wb : scratch + q;
  double* U = Q > 0 ? ub : U_out;
  double ll = 0.0, ab = 0.0;
  for (int i = 0; i < q; ++i) {
    ll += L[i] * L[i];
    ab += A[i] * B[i];
  }
  rc[0] = -ll - ab + sm;
  for (int i = 1; i < q; ++i) rc[i] = -(L[0] * L[i] + L[0] * L[i]) - (A[0] * B[i] + B[0] * A[i]);
  jordan_solve_block<Q>(L, rc, q, U);
  apply_wbar(w, q, eta, +1.0, inv_1pa, U, bp);
  for (int i = 0; i < q; ++i) {
    if (Q > 0) U_out[i] = U[i];
    qz[i] = -factor * rz[i] - bp[i];
  }
}

// min(T, max step from L along d) for one SOC block, T > 0: when L + T d is strictly inside the cone the
// whole segment is (convexity), so the step is >= T and the roots (sqrt, divisions) are not needed.
// soc_residual(L) (a square root) is computed only in that case: most cones never need it.
inline double bounded_step(const double* L, const double* d, int q, double T) {
  const double v0 = L[0] + T * d[0];
  if (v0 > 0.0) {
    double n2 = 0.0;
    for (int i = 1; i < q; ++i) {
      const double vi = L[i] + T * d[i];
      n2 += vi * vi;
    }
    if (v0 * v0 > n2) return T;
  }
  return std::min(T, soc_max_step_c(L, d, q, soc_residual(L, q)));
}

// Works on local arrays (registers for Q = 3; the stack for q <= kStackDim, else scratch of 3 q) and
// stores once at the end, so the outputs may share storage with the inputs: the solver keeps z2, dzs
// and dz in one buffer and u, dss and ds in another (solver.cpp, WorkArena).
template <int Q>
inline double direction_block(const double* w, int qr, double eta, double inv_1pa, const double* L, const double* z2,
                              const double* z1, double dtau, const double* u, double* dz_out, double* dzs_out,
                              double* dss_out, double* ds_out, double T, bool store_dz, bool store_lambda_space,
                              double* scratch) {
  const int q = Q > 0 ? Q : qr;
  constexpr int QS = Q > 0 ? Q : kStackDim;
  double zl[QS]{}, zsl[QS]{}, ssl[QS]{};  // initialized: GCC cannot see that q entries are set before use
  const bool stack = Q > 0 || q <= kStackDim;
  double* dz = stack ? zl : scratch;
  double* dzs = stack ? zsl : scratch + q;
  double* dss = stack ? ssl : scratch + 2 * q;
  for (int i = 0; i < q; ++i) dz[i] = z2[i] + dtau * z1[i];
  apply_wbar(w, q, eta, +1.0, inv_1pa, dz, dzs);
  for (int i = 0; i < q; ++i) dss[i] = (u ? u[i] : -L[i]) - dzs[i];  // u null: u = -lambda
  if (ds_out) apply_wbar(w, q, eta, +1.0, inv_1pa, dss, ds_out);
  for (int i = 0; i < q; ++i) {
    if (store_dz) dz_out[i] = dz[i];
    if (store_lambda_space) {
      dzs_out[i] = dzs[i];
      dss_out[i] = dss[i];
    }
  }
  return bounded_step(L, dzs, q, bounded_step(L, dss, q, T));
}
// direction_block<3> for the 4 consecutive 3-dim cones j .. j + 3 (rows o .. o + 11, pointers at row o),
// one vector lane per cone (kernels::Cones4), same operations per lane as the scalar code. The step
// bound: when all 8 segments (lambda + T dss, lambda + T dzs of the 4 cones) end strictly inside their
// cones at the group's incoming T, every bounded_step returns T (the common case); otherwise the group
// is bounded cone by cone in the scalar order. Bit-identical to direction_block<3> cone by cone.
SCANTWIN_SOCP_HOT inline bool inside4(const kernels::Cones4& L, const kernels::Cones4& d, double T) {
  using kernels::Lane4;
  const Lane4 zero = {0.0, 0.0, 0.0, 0.0};
  const Lane4 v0 = L.v[0] + T * d.v[0], v1 = L.v[1] + T * d.v[1], v2 = L.v[2] + T * d.v[2];
  const Lane4 n2 = (zero + v1 * v1) + v2 * v2;
  return kernels::all4((v0 > 0.0) & (v0 * v0 > n2));
}
SCANTWIN_SOCP_HOT inline double direction_block4(const NtScaling& W, int j, const double* w, const double* L,
                                                 const double* z2, const double* z1, double dtau, const double* u,
                                                 double* dz, double* dzs, double* dss, double* ds, double T,
                                                 bool store_dz, bool store_lambda_space) {
  using kernels::Cones4;
  using kernels::Lane4;
  Cones4 wb{}, a{}, b{}, zl{}, zs{}, ss{}, lam{};
  Lane4 eta{}, i1{};
  kernels::load_cones4(w, wb);
  kernels::load4(W.eta.data() + j, eta);
  kernels::load4(W.inv_1pa.data() + j, i1);
  kernels::load_cones4(z2, a);
  kernels::load_cones4(z1, b);
  for (int i = 0; i < 3; ++i) zl.v[i] = a.v[i] + dtau * b.v[i];
  kernels::apply_wbar4(wb, eta, +1.0, i1, zl, zs);
  kernels::load_cones4(L, lam);
  if (u) {
    kernels::load_cones4(u, a);
  } else {  // u = -lambda (the predictor)
    for (int i = 0; i < 3; ++i) a.v[i] = -lam.v[i];
  }
  for (int i = 0; i < 3; ++i) ss.v[i] = a.v[i] - zs.v[i];
  if (ds) {
    kernels::apply_wbar4(wb, eta, +1.0, i1, ss, b);
    kernels::store_cones4(b, ds);
  }
  if (store_dz) kernels::store_cones4(zl, dz);
  if (store_lambda_space) {
    kernels::store_cones4(zs, dzs);
    kernels::store_cones4(ss, dss);
  }
  if (inside4(lam, ss, T) && inside4(lam, zs, T)) return T;
  double zsl[12], ssl[12];
  kernels::store_cones4(zs, zsl);
  kernels::store_cones4(ss, ssl);
  for (int c = 0; c < 4; ++c) T = bounded_step(L + 3 * c, zsl + 3 * c, 3, bounded_step(L + 3 * c, ssl + 3 * c, 3, T));
  return T;
}

// corrector_block<3> for the 4 consecutive 3-dim cones j .. j + 3 (pointers at their first row), one
// lane per cone, the same operations per lane (bit-identical).
SCANTWIN_SOCP_HOT inline void corrector_block4(const NtScaling& W, int j, const double* w, const double* Lp,
                                               const double* Ap, const double* Bp, double sm, const double* rzp,
                                               double factor, double* Up, double* qzp) {
  using kernels::Cones4;
  using kernels::Lane4;
  const Lane4 zero = {0.0, 0.0, 0.0, 0.0};
  Cones4 L{}, A{}, B{}, rc{}, U{}, bp{}, wb{}, rz{};
  Lane4 eta{}, i1{};
  kernels::load_cones4(Lp, L);
  kernels::load_cones4(Ap, A);
  kernels::load_cones4(Bp, B);
  const Lane4 ll = ((zero + L.v[0] * L.v[0]) + L.v[1] * L.v[1]) + L.v[2] * L.v[2];
  const Lane4 ab = ((zero + A.v[0] * B.v[0]) + A.v[1] * B.v[1]) + A.v[2] * B.v[2];
  rc.v[0] = -ll - ab + sm;
  for (int i = 1; i < 3; ++i) rc.v[i] = -(L.v[0] * L.v[i] + L.v[0] * L.v[i]) - (A.v[0] * B.v[i] + B.v[0] * A.v[i]);
  // jordan_solve_block<3>
  Lane4 nrm{};
  kernels::sqrt4((zero + L.v[1] * L.v[1]) + L.v[2] * L.v[2], nrm);
  const Lane4 rho = (L.v[0] - nrm) * (L.v[0] + nrm);
  const Lane4 l1r1 = (zero + L.v[1] * rc.v[1]) + L.v[2] * rc.v[2];
  const Lane4 x0 = (L.v[0] * rc.v[0] - l1r1) / rho;
  U.v[0] = x0;
  for (int i = 1; i < 3; ++i) U.v[i] = (rc.v[i] - x0 * L.v[i]) / L.v[0];
  kernels::load_cones4(w, wb);
  kernels::load4(W.eta.data() + j, eta);
  kernels::load4(W.inv_1pa.data() + j, i1);
  kernels::apply_wbar4(wb, eta, +1.0, i1, U, bp);
  kernels::store_cones4(U, Up);
  kernels::load_cones4(rzp, rz);
  for (int i = 0; i < 3; ++i) rz.v[i] = -factor * rz.v[i] - bp.v[i];
  kernels::store_cones4(rz, qzp);
}

}  // namespace

SCANTWIN_SOCP_HOT
void corrector_rhs_z(const ConeLayout& K, const NtScaling& W, const VecIn& a, const VecIn& b, double sm,
                     const VecIn& rz, double factor, VecOut u, VecOut qz) {
  if (u.size() != K.num_rows || qz.size() != K.num_rows)
    throw std::logic_error("corrector_rhs_z: u and qz must have m entries");
  const int l = K.num_nonneg;
  const NtScaling::Vec& lam = W.lambda;
  for (int i = 0; i < l; ++i) {
    const double rc = -(lam[i] * lam[i]) - a[i] * b[i] + sm;
    u[i] = rc / lam[i];
    qz[i] = -factor * rz[i] - W.orth_w[i] * u[i];
  }
  std::vector<double> scratch;
  for (int j = 0; j < K.num_soc(); ++j) {
    const int q = K.soc_dims[j], o = K.soc_offsets[j];
    const double* w = W.wbar.data() + (o - l);
    if (four_3dim(K, j)) {  // 4 cones in vector lanes
      corrector_block4(W, j, w, lam.data() + o, a.data() + o, b.data() + o, sm, rz.data() + o, factor, u.data() + o,
                       qz.data() + o);
      j += 3;
    } else if (q == 3) {
      corrector_block<3>(w, 3, W.eta[j], W.inv_1pa[j], lam.data() + o, a.data() + o, b.data() + o, sm, rz.data() + o,
                         factor, u.data() + o, qz.data() + o, nullptr);
    } else {
      if (q > kStackDim && scratch.empty()) scratch.resize(2 * static_cast<size_t>(max_soc_dim(K)));
      corrector_block<0>(w, q, W.eta[j], W.inv_1pa[j], lam.data() + o, a.data() + o, b.data() + o, sm, rz.data() + o,
                         factor, u.data() + o, qz.data() + o, scratch.data());
    }
  }
}

SCANTWIN_SOCP_HOT
double finish_direction(const ConeLayout& K, const NtScaling& W, const VecIn& z2, const VecIn& z1, double dtau,
                        const double* u, VecOut dz, VecOut dzs, VecOut dss, double* ds, double cap, bool store_dz,
                        bool store_lambda_space) {
  const int m = K.num_rows, l = K.num_nonneg;
  if (dz.size() != m || dzs.size() != m || dss.size() != m)
    throw std::logic_error("finish_direction: dz, dzs, dss must have m entries");
  const NtScaling::Vec& lam = W.lambda;
  double t = cap;
  for (int i = 0; i < l; ++i) {
    const double dzi = z2[i] + dtau * z1[i];
    const double dzsi = W.orth_w[i] * dzi;
    const double dssi = (u ? u[i] : -lam[i]) - dzsi;
    if (store_dz) dz[i] = dzi;
    if (store_lambda_space) {
      dzs[i] = dzsi;
      dss[i] = dssi;
    }
    if (ds) ds[i] = W.orth_w[i] * dssi;
    if (dssi < 0.0) t = std::min(t, -lam[i] / dssi);
    if (dzsi < 0.0) t = std::min(t, -lam[i] / dzsi);
  }
  double* dsp = ds;
  std::vector<double> scratch;  // cones above kStackDim only
  for (int j = 0; j < K.num_soc(); ++j) {
    const int o = K.soc_offsets[j], q = K.soc_dims[j];
    if (four_3dim(K, j)) {
      t = direction_block4(W, j, W.wbar.data() + (o - l), lam.data() + o, z2.data() + o, z1.data() + o, dtau,
                           u ? u + o : nullptr, dz.data() + o, dzs.data() + o, dss.data() + o, dsp ? dsp + o : nullptr,
                           t, store_dz, store_lambda_space);
      j += 3;
      continue;
    }
    const double* w = W.wbar.data() + (o - l);
    double* dso = dsp ? dsp + o : nullptr;
    const double* uo = u ? u + o : nullptr;
    if (q > kStackDim && scratch.empty()) scratch.resize(3 * static_cast<size_t>(max_soc_dim(K)));
    t = q == 3 ? direction_block<3>(w, 3, W.eta[j], W.inv_1pa[j], lam.data() + o, z2.data() + o, z1.data() + o, dtau,
                                    uo, dz.data() + o, dzs.data() + o, dss.data() + o, dso, t, store_dz,
                                    store_lambda_space, nullptr)
               : direction_block<0>(w, q, W.eta[j], W.inv_1pa[j], lam.data() + o, z2.data() + o, z1.data() + o, dtau,
                                    uo, dz.data() + o, dzs.data() + o, dss.data() + o, dso, t, store_dz,
                                    store_lambda_space, scratch.data());
  }
  return t;
}

}  // namespace scantwin::socp
