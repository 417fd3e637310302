#include "designer/socp/termination.h"

#include <cmath>
#include <limits>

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

void hsde_residuals(const ScaledProblem& P, const Eigen::VectorXd& x, const Eigen::VectorXd& y,
                    const Eigen::VectorXd& z, const Eigen::VectorXd& s, double tau, double kappa, HsdeResiduals& r) {
  r.rx = P.G.transpose() * z + tau * P.c;
  if (P.A.rows() > 0) r.rx += P.A.transpose() * y;
  r.ry = P.A * x - tau * P.b;
  r.rz.resize(s.size());
  multiply_g(P, x, r.rz);
  r.rz += s - tau * P.h;
  r.rt = kappa + P.c.dot(x) + P.b.dot(y) + P.h.dot(z);
}

IterateMetrics evaluate_iterate(const ScaledProblem& P, const DataNorms& norms, const HsdeResiduals& r,
                                const Eigen::VectorXd& x, const Eigen::VectorXd& y, const Eigen::VectorXd& z,
                                const Eigen::VectorXd& s, double tau, double kappa) {
  IterateMetrics m;
  m.tau = tau;
  m.kappa = kappa;
  m.mu = (s.dot(z) + tau * kappa) / (P.cones.degree() + 1);
  m.cx = P.c.dot(x);
  m.hzby = P.h.dot(z) + P.b.dot(y);
  m.pcost = m.cx / tau;
  m.dcost = -m.hzby / tau;
  m.gap = s.dot(z) / (tau * tau);
  if (m.pcost < 0.0)
    m.relgap = m.gap / (-m.pcost);
  else if (m.dcost > 0.0)
    m.relgap = m.gap / m.dcost;
  else
    m.relgap = kInf;
  // Norms of the user-space iterate x^ = D x/tau, s^ = s/(E_G tau), y^ = E_A y/tau, z^ = E_G z/tau.
  const double nx = x.cwiseProduct(P.D).norm() / tau;
  const double ns = s.size() ? s.cwiseQuotient(P.EG).norm() / tau : 0.0;
  const double ny = y.size() ? y.cwiseProduct(P.EA).norm() / tau : 0.0;
  const double nz = z.size() ? z.cwiseProduct(P.EG).norm() / tau : 0.0;
  const double py = unscaled_norm(r.ry, P.EA) / tau / std::max(1.0, norms.b + nx);
  const double pz = unscaled_norm(r.rz, P.EG) / tau / std::max(1.0, norms.h + nx + ns);
  m.pres = std::max(py, pz);
  m.dres = unscaled_norm(r.rx, P.D) / tau / std::max(1.0, norms.c + ny + nz);
  // Certificates: A'y + G'z = rx - c tau, A x = ry + b tau, G x + s = rz + h tau.
  m.pinf_res = kInf;
  if (m.hzby < 0.0) m.pinf_res = unscaled_norm(r.rx, -tau, P.c, P.D) / (-m.hzby);
  m.dinf_res = kInf;
  if (m.cx < 0.0) {
    const double ax = unscaled_norm(r.ry, tau, P.b, P.EA);
    const double gs = unscaled_norm(r.rz, tau, P.h, P.EG);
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
