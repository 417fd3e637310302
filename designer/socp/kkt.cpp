#include "designer/socp/kkt.h"

#include <cmath>
#include <stdexcept>

namespace scantwin::socp {

void kkt_multiply(const ScaledProblem& P, const NtScaling& W, const Eigen::VectorXd& dx, const Eigen::VectorXd& dy,
                  const Eigen::VectorXd& dz, Eigen::VectorXd& ox, Eigen::VectorXd& oy, Eigen::VectorXd& oz) {
  ox = P.G.transpose() * dz;
  if (P.A.rows() > 0) ox += P.A.transpose() * dy;
  oy = P.A * dx;
  Eigen::VectorXd w2dz;
  apply_w2(P.cones, W, dz, w2dz);
  oz = P.G * dx - w2dz;
}

double KktSystem::residual(const Eigen::VectorXd& rx, const Eigen::VectorXd& ry, const Eigen::VectorXd& rz,
                           const Eigen::VectorXd& dx, const Eigen::VectorXd& dy, const Eigen::VectorXd& dz,
                           Eigen::VectorXd& ex, Eigen::VectorXd& ey, Eigen::VectorXd& ez) const {
  kkt_multiply(P_, *W_, dx, dy, dz, ex, ey, ez);
  ex = rx - ex;
  ey = ry - ey;
  ez = rz - ez;
  double e = ex.lpNorm<Eigen::Infinity>();
  if (ey.size()) e = std::max(e, ey.lpNorm<Eigen::Infinity>());
  if (ez.size()) e = std::max(e, ez.lpNorm<Eigen::Infinity>());
  return std::isfinite(e) ? e : std::numeric_limits<double>::infinity();
}

bool KktSystem::solve(const Eigen::VectorXd& rx, const Eigen::VectorXd& ry, const Eigen::VectorXd& rz,
                      Eigen::VectorXd& dx, Eigen::VectorXd& dy, Eigen::VectorXd& dz) {
  if (W_ == nullptr) throw std::logic_error("KktSystem::solve called before factor");
  if (!backend_.solve_once(rx, ry, rz, dx, dy, dz)) return false;
  double rhs = rx.lpNorm<Eigen::Infinity>();
  if (ry.size()) rhs = std::max(rhs, ry.lpNorm<Eigen::Infinity>());
  if (rz.size()) rhs = std::max(rhs, rz.lpNorm<Eigen::Infinity>());
  const double tol = 1e-14 * (1.0 + rhs);
  Eigen::VectorXd ex, ey, ez, cx, cy, cz, fx, fy, fz;
  double err = residual(rx, ry, rz, dx, dy, dz, ex, ey, ez);
  for (int k = 0; k < refinement_steps_ && err > tol; ++k) {
    if (!backend_.solve_once(ex, ey, ez, cx, cy, cz)) break;
    Eigen::VectorXd nx = dx + cx, ny = dy + cy, nz = dz + cz;
    const double nerr = residual(rx, ry, rz, nx, ny, nz, fx, fy, fz);
    ++total_refinements_;
    if (!(nerr < err)) break;  // refinement stopped helping: keep the better solution
    dx.swap(nx);
    dy.swap(ny);
    dz.swap(nz);
    ex.swap(fx);
    ey.swap(fy);
    ez.swap(fz);
    err = nerr;
  }
  last_residual_ = err / (1.0 + rhs);
  return dx.allFinite() && dy.allFinite() && dz.allFinite();
}

}  // namespace scantwin::socp
