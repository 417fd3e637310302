#include "designer/socp/kkt.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>
#include <vector>

#include "designer/socp/huge_alloc.h"

namespace scantwin::socp {

namespace {
// Relative residual of the unreduced system below which no further refinement step is taken, for
// up to 100 cone rows. The residual itself is computed with sums over the m cone rows (G' dz), whose
// rounding grows like sqrt(m) eps; demanding 1e-13 of a 9,000-row system made most refinement steps
// fight that noise. So the tolerance grows with sqrt(m / 100), capped at 10x (1e-12).
constexpr double kRefinementTolerance = 1e-13;
double refinement_tolerance(int m) {
  return kRefinementTolerance * std::clamp(std::sqrt(m / 100.0), 1.0, 10.0);
}
// Refinement continues only while a step cuts the residual by at least this factor (ECOS: IRERRFACT = 6).
// In the late, ill-conditioned iterations the residual of a step is often only 1.5-3x smaller than the
// last one and the step after that makes it larger again (the residual's own rounding in W^2 W^-2 of
// badly conditioned cones is the floor): those steps cost a solve each and gained nothing (N = 10,000:
// 52 -> 24 refinement steps, 20 -> 19 iterations, final residuals smaller).
constexpr double kMinRefinementGain = 6.0;
}  // namespace

void kkt_multiply(const ScaledProblem& P, const NtScaling& W, const Eigen::VectorXd& dx, const Eigen::VectorXd& dy,
                  const Eigen::VectorXd& dz, Eigen::VectorXd& ox, Eigen::VectorXd& oy, Eigen::VectorXd& oz) {
  ox.noalias() = P.Gr.transpose() * dz;
  if (P.A.rows() > 0) ox.noalias() += P.A.transpose() * dy;
  oy.noalias() = P.A * dx;
  apply_w2(P.cones, W, dz, oz);
  oz = -oz;
  oz.noalias() += P.Gr * dx;
}

double kkt_residual(const ScaledProblem& P, const NtScaling& W, const Eigen::VectorXd& rx, const Eigen::VectorXd& ry,
                    const VecIn& rz, const Eigen::VectorXd& dx, const Eigen::VectorXd& dy, const VecIn& dz,
                    Eigen::VectorXd& ex, Eigen::VectorXd& ey, VecOut ez) {
  // [rx; ry; rz] - K [dx; dy; dz] (kkt_multiply), the z block fused with W^2 and its norm in one pass.
  ex.noalias() = P.Gr.transpose() * dz;
  if (P.A.rows() > 0) ex.noalias() += P.A.transpose() * dy;
  ey.noalias() = P.A * dx;
  if (ez.size() != P.Gr.rows()) throw std::logic_error("kkt_residual: ez must have m entries");
  multiply_g_into(P, dx, ez.data());
  double e = ez.size() ? kkt_z_residual(P.cones, W, dz, rz, ez) : 0.0;
  ex = rx - ex;
  ey = ry - ey;  // elementwise, no temporaries
  e = std::max(e, ex.lpNorm<Eigen::Infinity>());
  if (ey.size()) e = std::max(e, ey.lpNorm<Eigen::Infinity>());
  return std::isfinite(e) ? e : std::numeric_limits<double>::infinity();
}

bool KktBackend::solve_residual(const Eigen::VectorXd& rx, const Eigen::VectorXd& ry, const VecIn& rz,
                                Eigen::VectorXd& dx, Eigen::VectorXd& dy, VecOut dz, Eigen::VectorXd& ex,
                                Eigen::VectorXd& ey, VecOut ez, double& err, bool /*store_ez*/, double* rz_max) {
  if (!solve_once(rx, ry, rz, dx, dy, dz)) return false;
  err = kkt_residual(P_, *W_, rx, ry, rz, dx, dy, dz, ex, ey, ez);
  if (rz_max) *rz_max = rz.size() ? rz.lpNorm<Eigen::Infinity>() : 0.0;
  return true;
}

bool KktBackend::correct(const Eigen::VectorXd& rx, const Eigen::VectorXd& ry, const VecIn& rz,
                         const Eigen::VectorXd& ex, const Eigen::VectorXd& ey, const VecIn& ez,
                         const Eigen::VectorXd& dx, const Eigen::VectorXd& dy, const VecIn& dz, Eigen::VectorXd& nx,
                         Eigen::VectorXd& ny, VecOut nz, Eigen::VectorXd& fx, Eigen::VectorXd& fy, VecOut fz,
                         double& nerr) {
  cz_.resize(P_.cones.num_rows);
  if (!solve_once(ex, ey, ez, cx_, cy_, cz_)) return false;
  nx = dx + cx_;
  ny = dy + cy_;
  nz = dz + cz_;
  nerr = kkt_residual(P_, *W_, rx, ry, rz, nx, ny, nz, fx, fy, fz);
  return nz.allFinite();
}

KktPath choose_kkt_path(const ScaledProblem& P) {
  // Both systems are solved to the same accuracy with refinement, but the normal equations square the
  // conditioning of each cone's W^{-1} into its columns and hold a cone's NT block dense on every column
  // it touches; the full KKT system does neither (nb, nql30 end "inaccurate" on the normal equations
  // and solve on the KKT system, sched_50_50_orig's 2,474-dim cone is a dense 2,474^2 block there).
  // What the normal equations buy is size: the CCP (2 variables, thousands of 3-dim cones on them) has
  // a 2 x 2 normal matrix against a KKT matrix of the size of G. So: the normal equations only where
  // their matrix has at most a quarter of the KKT matrix's entries.
  const ConeLayout& C = P.cones;
  const auto* op = P.Gr.outerIndexPtr();
  const auto* ip = P.Gr.innerIndexPtr();
  const double n = static_cast<double>(P.c.size()), p = static_cast<double>(P.b.size());
  const double nnz_a = static_cast<double>(P.A.nonZeros()), nnz_g = static_cast<double>(P.Gr.nonZeros());
  // Normal matrix: x and y diagonals, A, and per block the S (S + 1) / 2 entries of the S columns it
  // touches, counted once for consecutive blocks on the same columns (the CCP's cones all share theirs).
  double normal = n + p + nnz_a;
  std::vector<int> cols, prev;
  auto block = [&](int r0, int q) {
    cols.clear();
    for (int r = r0; r < r0 + q; ++r)
      for (auto k = op[r]; k < op[r + 1]; ++k) cols.push_back(ip[k]);
    std::sort(cols.begin(), cols.end());
    cols.erase(std::unique(cols.begin(), cols.end()), cols.end());
    if (cols == prev) return;
    const double s = static_cast<double>(cols.size());
    normal += s * (s + 1.0) / 2.0;
    prev.swap(cols);
  };
  for (int i = 0; i < C.num_nonneg; ++i) block(i, 1);
  // KKT matrix: the diagonals, A, G, the small cones' dense blocks, the large cones' expansion.
  double kkt = n + p + static_cast<double>(C.num_rows) + nnz_a + nnz_g;
  for (int j = 0; j < C.num_soc(); ++j) {
    const int q = C.soc_dims[j];
    block(C.soc_offsets[j], q);
    kkt += q > kKktExpandAbove ? 2.0 * q + 1.0 : q * (q - 1.0) / 2.0;
  }
  return 4.0 * normal <= kkt ? KktPath::NormalEquations : KktPath::FullKkt;
}

KktSystem::KktSystem(const ScaledProblem& P, KktBackend& backend, int refinement_steps)
    : P_(P), backend_(backend), refinement_steps_(refinement_steps) {
  stride_ = (static_cast<size_t>(P.cones.num_rows) + 7) / 8 * 8;
  block_ = std::max<size_t>(1, stride_ * 2);
  block_p_ = HugePageAllocator<double>().allocate(block_);
}

KktSystem::~KktSystem() { HugePageAllocator<double>().deallocate(block_p_, block_); }

bool KktSystem::solve(const Eigen::VectorXd& rx, const Eigen::VectorXd& ry, const VecIn& rz, Eigen::VectorXd& dx,
                      Eigen::VectorXd& dy, VecOut dz) {
  if (!factored_) throw std::logic_error("KktSystem::solve called before factor");
  const Eigen::Index m = P_.cones.num_rows;
  if (rz.size() != m || dz.size() != m) throw std::logic_error("KktSystem::solve: rz and dz must have m entries");
  ++total_solves_;
  if (accurate_) return backend_.solve_once(rx, ry, rz, dx, dy, dz);
  // ||rz||_inf from the solve's pass (no pass of its own).
  double err = 0.0, rz_max = 0.0;
  const bool store = refining_ && refinement_steps_ > 0;
  if (!backend_.solve_residual(rx, ry, rz, dx, dy, dz, ex_, ey_, slot(kEz), err, store, &rz_max)) return false;
  double rhs = std::max(rx.lpNorm<Eigen::Infinity>(), rz_max);
  if (ry.size()) rhs = std::max(rhs, ry.lpNorm<Eigen::Infinity>());
  const double tol = refinement_tolerance(P_.cones.num_rows) * (1.0 + rhs);
  accurate_ = err <= tol;
  refining_ = err > tol;
  // A correction is due but the residual was not kept: the same solve again, keeping it (the same
  // operations, so the same dx, dy, dz and err).
  if (refining_ && refinement_steps_ > 0 && !store &&
      !backend_.solve_residual(rx, ry, rz, dx, dy, dz, ex_, ey_, slot(kEz), err, true, nullptr))
    return false;
  // The current solution's z part lives in the caller's dz or in the spare slot, the trial's in the
  // other (swapped by pointer): one copy into dz at the end at most, not one per kept step.
  double* cur = dz.data();
  double* spare = slot(kNz).data();
  for (int k = 0; k < refinement_steps_ && err > tol; ++k) {
    double nerr = 0.0;
    const Eigen::Map<const Eigen::VectorXd> cur_z(cur, m);
    // The trial's residual overwrites the current one in place (correct() reads e before writing f):
    // once a trial is computed the current residual is not needed again, kept or not.
    if (!backend_.correct(rx, ry, rz, ex_, ey_, slot(kEz), dx, dy, cur_z, nx_, ny_,
                          Eigen::Map<Eigen::VectorXd>(spare, m), fx_, fy_, slot(kEz), nerr))
      break;
    ++total_refinements_;
    if (!(nerr < err)) break;  // refinement stopped helping: keep the better solution
    dx.swap(nx_);
    dy.swap(ny_);
    std::swap(cur, spare);
    ex_.swap(fx_);
    ey_.swap(fy_);
    const bool slow = nerr > err / kMinRefinementGain;
    err = nerr;
    if (slow) break;  // kept the better solution; further steps would gain little (see kMinRefinementGain)
  }
  if (cur != dz.data()) dz = Eigen::Map<const Eigen::VectorXd>(cur, m);
  last_residual_ = err / (1.0 + rhs);
  // dz is finite: the backend's solve returned true, and a correction is only taken if correct() did.
  return dx.allFinite() && dy.allFinite();
}

}  // namespace scantwin::socp
