// The interior-point iteration (homogeneous self-dual embedding, Nesterov-Todd scaling, Mehrotra
// predictor-corrector), following ECOS (Domahidi, Chu, Boyd 2013) and CVXOPT conelp (Vandenberghe 2010).
//
// Embedding (scaled data, see equilibration.h):
//   A'y + G'z + c tau = 0,  A x - b tau = 0,  G x + s - h tau = 0,  kappa + c'x + b'y + h'z = 0,
//   (s, z) in K x K*, tau, kappa >= 0,  s o z = 0,  tau kappa = 0.
// Each Newton step solves K d1 = [-c; b; h] (once per iteration) and K d2 = [qx; qy; qz] (affine and
// combined), then d = d2 + dtau d1 with dtau from the (tau, kappa) row, ds = W (lambda \ r_c - W dz).
#include "designer/socp/solver.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <utility>

#include "designer/socp/cones.h"
#include "designer/socp/equilibration.h"
#include "designer/socp/huge_alloc.h"
#include "designer/socp/kkt.h"
#include "designer/socp/target.h"
#include "designer/socp/termination.h"

namespace scantwin::socp {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// Ruiz passes as in ECOS (EQUIL_ITERS = 3). Ten passes (before 2026-12) drove the per-pass scales into
// their clamp on the CCP rows and left a badly balanced start (h'z ~ 1e7): iterations 17/20/24/24 on the
// benchmark cases (N = 100, 1,000, 10,000, F25) vs 13/16/20/23 with three (bench/socp/RESULTS_socp.md).
constexpr int kEquilibrationPasses = 3;
constexpr double kStepFraction = 0.99;  // ECOS gamma
constexpr double kMinStep = 1e-8;
constexpr double kSigmaMin = 1e-4;
// Mehrotra's balancing of the start point (his starting-point heuristic for LP, SIAM J. Optim. 2(4), 1992,
// factor 0.5): after both are shifted into the cone, s += f (s'z / e'z) e and z += f (s'z / e's) e, so that
// neither is much closer to the boundary than its complementarity product asks. f = 0.1 from a sweep over
// 493 problems (the CCP subproblems of the 24 cases of tools/design_audit, the benchmark shapes and the
// public test cases): 9281 iterations in all with no balancing (ECOS's and CVXOPT's start), 8897 / 8783 /
// 8903 / 8980 / 8842 with f = 0.05 / 0.1 / 0.2 / 0.5 / 1, every problem's verdict kept or improved at
// 0.1; on 481 held-out subproblems (24 cases of another seed) 9097 -> 8663 (bench/RESULTS.md, session 10).
constexpr double kStartBalance = 0.1;

// A search direction's n-, p-sized parts and scalars. Its m-sized parts live in two buffers shared by
// the predictor and the corrector (DirBuffers, WorkArena): the predictor's dz and ds are never used,
// and its dzs, dss are dead once the corrector's right-hand side is built, so the corrector overwrites
// them.
struct Dir {
  Eigen::VectorXd dx, dy;
  double dtau = 0, dkappa = 0;
};
struct DirBuffers {
  // dzs = W dz, dss = W^{-1} ds (lambda space). dz and dzs are one buffer, ds and dss the other: the
  // predictor stores dzs, dss only, the corrector dz, ds only (finish_direction).
  Eigen::Map<Eigen::VectorXd> dz, ds, dzs, dss;
};

struct Iterate {
  Eigen::VectorXd x, y;
  Eigen::Map<Eigen::VectorXd> z, s;  // in the work arena
  double tau = 1, kappa = 1;
  Iterate(double* zp, double* sp, Eigen::Index m) : z(zp, m), s(sp, m) {}
};

// One block for the m-sized vectors that every iteration touches (iterates, direction buffers, u), from
// HugePageAllocator: a cold solve's first touch of them costs a fault per 2 MiB instead of per 4 KiB.
// Not zero-filled: each vector is written before it is read. Slots are 64 bytes apart in multiples
// from the block's start; the block is 2 MiB-aligned when mapped (>= 512 KiB), else only malloc's 16
// bytes (the maps are declared unaligned, so either is correct).
class WorkArena {
 public:
  WorkArena(Eigen::Index m, int slots)
      : m_(m), stride_((static_cast<size_t>(m) + 7) / 8 * 8), n_(std::max<size_t>(1, stride_ * slots)),
        p_(alloc_.allocate(n_)) {}
  ~WorkArena() { alloc_.deallocate(p_, n_); }
  WorkArena(const WorkArena&) = delete;
  WorkArena& operator=(const WorkArena&) = delete;
  double* slot(int k) const { return p_ + stride_ * static_cast<size_t>(k); }
  Eigen::Map<Eigen::VectorXd> map(int k) const { return Eigen::Map<Eigen::VectorXd>(slot(k), m_); }

 private:
  HugePageAllocator<double> alloc_;
  Eigen::Index m_;
  size_t stride_, n_;
  double* p_;
};

// Shift u into the interior: if u is not comfortably inside K, u += (1 - min margin) e (CVXOPT conelp).
void shift_into_cone(const ConeLayout& K, VecOut u) {
  if (u.size() == 0) return;
  const double margin = min_cone_margin(K, u);
  if (margin <= 1e-8 * std::max(1.0, u.norm())) add_identity(K, 1.0 - margin, u);
}

// Fills r (whose s and z are sized m and may be its own storage: each entry is read before it is
// written) and returns it.
Result make_result(Result& r, Status status, const ScaledProblem& P, const Iterate& it, const IterateMetrics& m,
                   int iterations) {
  r.status = status;
  r.iterations = iterations;
  double fx = 1.0 / it.tau, fy = 1.0 / it.tau;  // divide primal and dual parts by tau ...
  if (status == Status::PrimalInfeasible) {     // ... or normalize the certificate
    fx = 0.0;
    fy = 1.0 / (-m.hzby);
  } else if (status == Status::DualInfeasible) {
    fx = 1.0 / (-m.cx);
    fy = 0.0;
  }
  r.x = fx * P.D.cwiseProduct(it.x);
  // s = fx s~ ./ E_G, z = fy E_G .* z~ with E_G per block (equilibration.h).
  const ConeLayout& K = P.cones;
  if (r.s.size() != K.num_rows || r.z.size() != K.num_rows) throw std::logic_error("make_result: s, z not sized m");
  auto unscale = [&](int i0, int i1, double eg) {
    for (int i = i0; i < i1; ++i) {
      r.s[i] = fx * (it.s[i] / eg);
      r.z[i] = fy * (eg * it.z[i]);
    }
  };
  for (int i = 0; i < K.num_nonneg; ++i) unscale(i, i + 1, P.EGb[i]);
  for (int j = 0; j < K.num_soc(); ++j)
    unscale(K.soc_offsets[j], K.soc_offsets[j] + K.soc_dims[j], P.EGb[K.num_nonneg + j]);
  r.y = fy * P.EA.cwiseProduct(it.y);
  if (status == Status::PrimalInfeasible) {
    r.primal_objective = kInf;
    r.dual_objective = kInf;
  } else if (status == Status::DualInfeasible) {
    r.primal_objective = -kInf;
    r.dual_objective = -kInf;
  } else {
    r.primal_objective = m.pcost;
    r.dual_objective = m.dcost;
  }
  r.primal_residual = m.pres;
  r.dual_residual = m.dres;
  r.gap = m.gap;
  r.relative_gap = m.relgap;
  return std::move(r);
}

double merit(const IterateMetrics& m) {
  return std::max({m.pres, m.dres, std::min(m.gap, m.relgap)});
}

}  // namespace

Result solve(const Problem& problem, const Settings& settings) {
  const auto t0 = std::chrono::steady_clock::now();
  problem.validate();
  settings.validate();
  // One huge-page arena for the solve's O(m) arrays (huge_alloc.h), declared first so that it outlives
  // every array it holds. Its size bounds what this solve allocates (virtual: only what is used is
  // touched): per cone row ~14 doubles (h, NT scaling, iterates, directions, Newton and KKT work
  // vectors), per nonzero of G 28 bytes (row-major copy and the backend's copy with its columns), per
  // block (orthant row or cone) ~120 bytes of scales and backend metadata.
  const size_t rows = static_cast<size_t>(problem.num_cone_rows()), nnz = static_cast<size_t>(problem.G.nonZeros());
  const size_t blocks = static_cast<size_t>(problem.num_nonneg) + problem.soc_dims.size();
  // Only where an m-vector would take huge pages of its own anyway (>= 512 KiB: N >= ~22,000 cones);
  // smaller solves keep malloc's (reused) memory.
  const bool large = 8 * rows >= HugePageAllocator<double>::kMinBytes;
  const HugeArenaScope arena_scope(large ? 2 * (8 * 16 * rows + 28 * nnz + 128 * blocks) + (std::size_t{4} << 20) : 0);
  const ScaledProblem P = equilibrate(problem, settings.equilibrate ? kEquilibrationPasses : 0);
  const ConeLayout& K = P.cones;
  const int n = problem.num_variables(), p = problem.num_equalities(), m = problem.num_cone_rows();
  DataNorms norms{problem.b.norm(), problem.h.norm(), problem.c.norm()};

  std::unique_ptr<KktBackend> backend = settings.dense_reference_backend
                                            ? make_dense_backend(P, settings.static_regularization)
                                            : make_cholmod_backend(P, settings.static_regularization);
  KktSystem kkt(P, *backend, settings.refinement_steps);
  const DenseGroups* groups = backend->dense_groups();  // the residual pass's 4-cone groups (termination.h)
  auto finish = [&](Result r) {
    r.solve_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    r.linear_solves = kkt.total_solves();
    r.refinement_steps = kkt.total_refinements();
    return r;
  };

  // ---- Initial point (ECOS / CVXOPT conelp): W = I.
  NtScaling W;
  set_identity_scaling(K, W);
  // Two iterate buffers: cur points to one, best (the fallback iterate) to either. The step is taken in
  // place unless cur is best, then into the other buffer (no copy of the best iterate per iteration).
  // The first iterate buffer (z, s) is the result's own z and s: that storage is handed to the caller
  // anyway, so a solve touches two m-vectors less of fresh memory (in this VM first touches cost ~2 ms
  // per MB, huge_alloc.h); make_result unscales in place. Advised for huge pages like the arena.
  Result out;
  out.z.resize(m);
  out.s.resize(m);
  advise_huge_pages(out.z.data(), sizeof(double) * static_cast<size_t>(m));
  advise_huge_pages(out.s.data(), sizeof(double) * static_cast<size_t>(m));
  // Arena slots: 0-1 the second iterate buffer (z, s); 2 and 3 the directions' buffers, each holding
  // in turn what one pass reads and the next writes (finish_direction and corrector_rhs_z read a
  // cone's inputs before writing its outputs): 2 = the Newton solve's z2 -> the predictor's dzs -> the
  // corrector's z2 -> its dz; 3 = the predictor's dss -> the corrector's u -> its ds. 4 = z1 of
  // K d1 = [-c; b; h], 5 = the z right-hand side qz, 6 = the residual rz. (13 slots and a separate
  // result before 2026-12-13: 43 MB less fresh memory per solve at N = 100,000.)
  WorkArena arena(m, 7);
  Iterate bufs[2] = {Iterate(out.z.data(), out.s.data(), m), Iterate(arena.slot(0), arena.slot(1), m)};
  Iterate* cur = &bufs[0];
  // m-sized work vectors are few and reused across phases (their first touch is a page fault each 4 KiB:
  // half of a cold solve's time at N >= 10,000 before 2026-12, bench/socp/RESULTS_socp.md).
  // The Newton solves' z parts (z1 of K d1 = [-c; b; h], z2 of the direction's solve) and the z
  // right-hand side qz are arena slots too (the KKT layer takes them as Eigen::Ref).
  Eigen::VectorXd x1, y1, x2, y2, qx, qy;
  Eigen::Map<Eigen::VectorXd> z1 = arena.map(4), z2 = arena.map(2), qz = arena.map(5);
  Eigen::Map<Eigen::VectorXd> u = arena.map(3);
  Eigen::VectorXd zero_n = Eigen::VectorXd::Zero(n), zero_p = Eigen::VectorXd::Zero(p), tmp_x, tmp_y;
  auto start_failed = [&]() {
    IterateMetrics none;
    Iterate& empty = bufs[0];
    empty.x = zero_n;
    empty.y = zero_p;
    empty.z.setZero();
    empty.s.setZero();
    empty.tau = empty.kappa = 1.0;
    return finish(make_result(out, Status::NumericalError, P, empty, none, 0));
  };
  if (!kkt.factor(W) || !kkt.solve(zero_n, P.b, P.h, cur->x, tmp_y, z1)) return start_failed();
  cur->s = -z1;  // G x - z = h  =>  s = h - G x = -z (least-squares primal point)
  shift_into_cone(K, cur->s);
  qz.setZero();  // the zero right-hand side (qz is overwritten by the first predictor)
  if (!kkt.solve(-P.c, zero_p, qz, tmp_x, cur->y, z1)) return start_failed();
  cur->z = z1;
  shift_into_cone(K, cur->z);
  // Both strictly inside now (shift_into_cone), so s'z > 0, e's > 0 and e'z > 0.
  const double sz0 = cur->s.dot(cur->z), es0 = identity_dot(K, cur->s), ez0 = identity_dot(K, cur->z);
  if (sz0 > 0.0 && es0 > 0.0 && ez0 > 0.0 && std::isfinite(sz0)) {
    add_identity(K, kStartBalance * sz0 / ez0, cur->s);
    add_identity(K, kStartBalance * sz0 / es0, cur->z);
  }
  cur->tau = 1.0;
  cur->kappa = 1.0;

  const Iterate* best = cur;  // the start point until an iterate with finite residuals is seen
  IterateMetrics best_m;
  double best_merit = kInf;
  HsdeResiduals r(arena.slot(6), m);
  IterateMetrics met;
  Dir aff, cmb;   // predictor and corrector directions (buffers reused across iterations)
  DirBuffers db{arena.map(2), arena.map(3), arena.map(2), arena.map(3)};  // their m-sized parts (see slots)

  std::FILE* log = settings.log_file ? settings.log_file : stdout;
  if (settings.verbose)
    std::fprintf(log, "%4s %14s %14s %9s %9s %9s %9s %9s %8s %4s\n", "it", "pcost", "dcost", "gap", "pres", "dres",
                "kap/tau", "mu", "step", "ref");

  Status stop = Status::MaxIterations;
  int iter = 0;
  double last_step = 0.0;
  // After a step, r, W and qz already hold cur's residuals, NT scaling and predictor right-hand side
  // (taken in the step's pass; scaling_ok: whether the scaling exists).
  bool after_step = false, scaling_ok = false;
  for (;; ++iter) {
    if (!after_step) hsde_residuals(P, cur->x, cur->y, cur->z, cur->s, cur->tau, cur->kappa, r, groups);
    met = evaluate_iterate(P, norms, r, cur->x, cur->y, cur->tau, cur->kappa);
    if (settings.verbose)
      std::fprintf(log, "%4d %+14.7e %+14.7e %9.2e %9.2e %9.2e %9.2e %9.2e %8.4f %4d\n", iter, met.pcost, met.dcost,
                  met.gap, met.pres, met.dres, met.kappa / met.tau, met.mu, last_step, kkt.total_refinements());
    const Verdict v = check_termination(met, settings.feastol, settings.abstol, settings.reltol);
    if (v == Verdict::Optimal) return finish(make_result(out, Status::Solved, P, *cur, met, iter));
    if (v == Verdict::PrimalInfeasible) return finish(make_result(out, Status::PrimalInfeasible, P, *cur, met, iter));
    if (v == Verdict::DualInfeasible) return finish(make_result(out, Status::DualInfeasible, P, *cur, met, iter));
    if (std::isfinite(met.pres) && std::isfinite(met.dres)) {
      const double mer = merit(met);
      if (mer < best_merit) {
        best_merit = mer;
        best = cur;  // now protected from in-place steps
        best_m = met;
      }
    }
    if (iter >= settings.max_iterations) {
      stop = Status::MaxIterations;
      break;
    }

    // ---- Scaling and factorization.
    // qz: the predictor's right-hand side, formed with the scaling (here, or in the step's pass).
    // Its reduction is taken in the factorization pass (kkt.h); qz is not written again until the
    // predictor's solve.
    const VecIn qz_in(qz);
    if (!after_step) scaling_ok = compute_nt_scaling_and_affine_rhs(K, cur->s, cur->z, r.rz, W, qz);
    after_step = false;
    if (!scaling_ok || !kkt.factor(W, &qz_in)) {
      stop = Status::NumericalError;
      break;
    }
    const double tau = cur->tau, kappa = cur->kappa;
    if (!kkt.solve(-P.c, P.b, P.h, x1, y1, z1)) {
      stop = Status::NumericalError;
      break;
    }
    const double den = -kappa / tau + P.c.dot(x1) + P.b.dot(y1) + P.h.dot(z1);

    // One Newton direction from its z right-hand side qz (u = lambda \ rc, built by the caller), rtk and
    // the residual factor (1 - sigma); returns the largest step keeping lambda + t dss, lambda + t dzs,
    // tau and kappa feasible (-1 on failure).
    // Steps beyond cap do not matter (the predictor uses min(1, step), the corrector min(0.99 step, 1)),
    // so the step search is capped there.
    auto direction = [&](double rtk, double factor, Dir& d, const double* u_or_minus_lambda, bool form_ds,
                         double cap) -> double {
      qx = -factor * r.rx;
      qy = -factor * r.ry;
      if (!kkt.solve(qx, qy, qz, x2, y2, z2)) return -1.0;
      const double qt = -factor * r.rt;
      d.dtau = (qt - rtk / tau - P.c.dot(x2) - P.b.dot(y2) - P.h.dot(z2)) / den;
      d.dx = x2 + d.dtau * x1;
      d.dy = y2 + d.dtau * y1;
      // dz = z2 + dtau z1, dzs = W dz, dss = u - dzs, ds = W dss, and the cone step bound, in one pass.
      // The predictor (form_ds false) keeps dzs, dss for the corrector; the corrector keeps dz, ds.
      double a = finish_direction(K, W, z2, z1, d.dtau, u_or_minus_lambda, db.dz, db.dzs, db.dss,
                                  form_ds ? db.ds.data() : nullptr, cap, form_ds, !form_ds);
      d.dkappa = (rtk - kappa * d.dtau) / tau;
      if (!std::isfinite(d.dtau) || !std::isfinite(d.dkappa)) return -1.0;
      if (d.dtau < 0.0) a = std::min(a, -tau / d.dtau);
      if (d.dkappa < 0.0) a = std::min(a, -kappa / d.dkappa);
      return a;
    };

    // ---- Predictor (affine scaling): rc = -lambda o lambda (u = -lambda), rtk = -tau kappa, sigma = 0.
    // Its ds is not needed (only dss, dzs, dtau, dkappa enter the corrector).
    const double step_aff = direction(-tau * kappa, 1.0, aff, nullptr, false, 1.0);  // u = -lambda
    if (!(step_aff >= 0.0)) {
      stop = Status::NumericalError;
      break;
    }
    const double alpha_aff = std::min(1.0, step_aff);
    const double sigma = std::clamp(std::pow(1.0 - alpha_aff, 3), kSigmaMin, 1.0);
    const double mu = met.mu;

    // ---- Corrector: rc = -lambda o lambda - (W^{-1} ds_a) o (W dz_a) + sigma mu e.
    corrector_rhs_z(K, W, db.dss, db.dzs, sigma * mu, r.rz, 1.0 - sigma, u, qz);  // the predictor's dss, dzs
    const double rtk = -tau * kappa - aff.dtau * aff.dkappa + sigma * mu;
    const double alpha_max = direction(rtk, 1.0 - sigma, cmb, u.data(), true, 2.0 / kStepFraction);
    if (!(alpha_max >= 0.0)) {
      stop = Status::NumericalError;
      break;
    }
    const double alpha = std::min(kStepFraction * alpha_max, 1.0);
    last_step = alpha;
    if (!(alpha > kMinStep)) {
      stop = Status::NumericalError;  // stalled
      break;
    }
    // The step in place, or into the other buffer when cur is the protected best iterate (same arithmetic);
    // z and s in one pass with their finiteness check, the new iterate's residuals, NT scaling and
    // predictor right-hand side (the next iteration's; discarded if the step is not finite). The
    // current W and qz are dead here (the corrector's solve and direction are done).
    Iterate& nxt = cur == best ? bufs[cur == &bufs[0] ? 1 : 0] : *cur;
    nxt.x = cur->x + alpha * cmb.dx;
    nxt.y = cur->y + alpha * cmb.dy;
    nxt.tau = cur->tau + alpha * cmb.dtau;
    nxt.kappa = cur->kappa + alpha * cmb.dkappa;
    const ConeStep step{cur->z.data(), cur->s.data(), db.dz.data(), db.ds.data(), alpha};
    const bool zs_finite =
        step_residuals_and_scaling(P, nxt.x, nxt.y, step, nxt.z, nxt.s, nxt.tau, nxt.kappa, r, W, qz, scaling_ok, groups);
    after_step = true;
    cur = &nxt;
    if (!cur->x.allFinite() || !cur->y.allFinite() || !zs_finite || !std::isfinite(cur->tau) ||
        !std::isfinite(cur->kappa)) {
      stop = Status::NumericalError;
      break;
    }
  }

  // ---- No full-accuracy verdict: fall back to the best iterate at reduced accuracy, else report why.
  if (best_merit < kInf &&
      meets_optimality(best_m, settings.feastol_inacc, settings.abstol_inacc, settings.reltol_inacc))
    return finish(make_result(out, Status::Inaccurate, P, *best, best_m, iter));
  if (stop == Status::NumericalError && best_merit < kInf)
    return finish(make_result(out, Status::NumericalError, P, *best, best_m, iter));
  return finish(make_result(out, stop, P, stop == Status::MaxIterations ? *cur : *best,
                            stop == Status::MaxIterations ? met : best_m, iter));
}

}  // namespace scantwin::socp
