// The interior-point iteration (homogeneous self-dual embedding, Nesterov-Todd scaling, Mehrotra
// predictor-corrector), following ECOS (Domahidi, Chu, Boyd 2013) and CVXOPT conelp (Vandenberghe 2010).
//
// Embedding (scaled data, see equilibration.h):
//   A'y + G'z + c tau = 0,  A x - b tau = 0,  G x + s - h tau = 0,  kappa + c'x + b'y + h'z = 0,
//   (s, z) in K x K*, tau, kappa >= 0,  s o z = 0,  tau kappa = 0.
// Each Newton step solves K d1 = [-c; b; h] (once per iteration) and K d2 = [qx; qy; qz] (affine and
// combined), then d = d2 + dtau d1 with dtau from the (tau, kappa) row, ds = W (lambda \ r_c - W dz).
//
// solve() runs the steps of InteriorPointSolver (the solver state, as Clarabel's main loop does):
//   set_initial_point, then per iteration compute_residuals -> check_termination -> remember_if_best
//   -> update_kkt -> predictor -> corrector -> take_step, and, without a verdict, best_iterate_result.
// take_step's pass also computes the new iterate's residuals, NT scaling and predictor right-hand side
// (step_residuals_and_scaling), so that the next compute_residuals and update_kkt skip those passes.
#include "designer/socp/solver.h"
#include "designer/socp/presolve.h"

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
#include "designer/socp/rebalance.h"
#include "designer/socp/target.h"
#include "designer/socp/termination.h"

namespace scantwin::socp {

namespace {

using Clock = std::chrono::steady_clock;
constexpr double kInf = std::numeric_limits<double>::infinity();
// Ruiz passes as in ECOS (EQUIL_ITERS = 3). More passes drive the per-pass scales into their clamp on
// the CCP rows and leave a badly balanced start (h'z ~ 1e7) that costs iterations
// (bench/socp/RESULTS_socp.md).
constexpr int kEquilibrationPasses = 3;
constexpr double kStepFraction = 0.99;  // ECOS gamma
constexpr double kMinStep = 1e-8;
constexpr double kSigmaMin = 1e-4;
// Mehrotra's balancing of the start point (his starting-point heuristic for LP, SIAM J. Optim. 2(4), 1992,
// factor 0.5): after both are shifted into the cone, s += f (s'z / e'z) e and z += f (s'z / e's) e, so that
// neither is much closer to the boundary than its complementarity product asks. f = 0.1 gave the fewest
// iterations over the designer's CCP subproblems, the benchmark shapes and the public test cases, with no
// problem's verdict worse, and held on subproblems of another seed (the sweep: bench/RESULTS.md).
constexpr double kStartBalance = 0.1;

// A search direction's n-, p-sized parts and scalars. Its m-sized parts live in two buffers shared by
// the predictor and the corrector (DirBuffers): the predictor's dz and ds are never used, and its dzs,
// dss are dead once the corrector's right-hand side is built, so the corrector overwrites them.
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
  Eigen::Map<Eigen::VectorXd> z, s;  // in the work arena or the result's storage
  double tau = 1, kappa = 1;
  Iterate(double* zp, double* sp, Eigen::Index m) : z(zp, m), s(sp, m) {}
};

// An iterate of the homogeneous embedding in the user's units, not divided by tau (x = D x~, y = E_A y~,
// s = s~ / E_G, z = E_G z~): what a rebalancing restart hands to the next solver (rebalance.h).
struct WarmStart {
  Eigen::VectorXd x, y, z, s;
  double tau = 1, kappa = 1;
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

// The work arena's slots. Few m-vectors, reused across the phases of an iteration, because each fresh
// page's first touch is a fault (in this VM about as costly as the arithmetic of a cold solve).
// The direction buffers each hold in turn what one pass reads and the next writes (finish_direction and
// corrector_rhs_z read a cone's inputs before writing its outputs):
//   kZBuffer: the Newton solve's z2 -> the predictor's dzs -> the corrector's z2 -> its dz;
//   kSBuffer: the predictor's dss -> the corrector's u -> its ds.
enum WorkSlot : int {
  kIterateZ,   // the second iterate buffer's z
  kIterateS,   // ... and s
  kZBuffer,
  kSBuffer,
  kZ1,         // z part of K d1 = [-c; b; h]
  kQz,         // the z right-hand side qz of the direction solves
  kRz,         // the residual rz (HsdeResiduals)
  kNumSlots
};

// Shift u into the interior: if u is not comfortably inside K, u += (1 - min margin) e (CVXOPT conelp).
void shift_into_cone(const ConeLayout& K, VecOut u) {
  if (u.size() == 0) return;
  const double margin = min_cone_margin(K, u);
  if (margin <= 1e-8 * std::max(1.0, u.norm())) add_identity(K, 1.0 - margin, u);
}

// f(i0, i1, eg) for every block of rows (an orthant row or a whole cone) with its scale E_G.
template <class F>
void for_each_block(const ScaledProblem& P, F&& f) {
  const ConeLayout& K = P.cones;
  for (int i = 0; i < K.num_nonneg; ++i) f(i, i + 1, P.EGb[i]);
  for (int j = 0; j < K.num_soc(); ++j)
    f(K.soc_offsets[j], K.soc_offsets[j] + K.soc_dims[j], P.EGb[K.num_nonneg + j]);
}

void set_residuals(Result& r, const IterateMetrics& m) {
  r.primal_residual = m.pres;
  r.dual_residual = m.dres;
  r.gap = m.gap;
  r.relative_gap = m.relgap;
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
  for_each_block(P, [&](int i0, int i1, double eg) {
    for (int i = i0; i < i1; ++i) {
      r.s[i] = fx * (it.s[i] / eg);
      r.z[i] = fy * (eg * it.z[i]);
    }
  });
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
  set_residuals(r, m);
  return std::move(r);
}

double merit(const IterateMetrics& m) {
  return std::max({m.pres, m.dres, std::min(m.gap, m.relgap)});
}

Status status_of(Verdict v) {
  switch (v) {
    case Verdict::Optimal: return Status::Solved;
    case Verdict::PrimalInfeasible: return Status::PrimalInfeasible;
    case Verdict::DualInfeasible: return Status::DualInfeasible;
    case Verdict::Continue: break;
  }
  throw std::logic_error("status_of: Verdict::Continue is not a result");
}

// The bytes to reserve for one solve's huge-page arena (huge_alloc.h), 0 for none. The reservation is
// virtual (only what is used is touched) and bounds what the solve allocates: per cone row ~14 doubles
// (h, NT scaling, iterates, directions, Newton and KKT work vectors), per nonzero of G 28 bytes
// (row-major copy and the backend's copy with its columns), per block (orthant row or cone) ~120 bytes
// of scales and backend metadata. Only where an m-vector would take huge pages of its own anyway
// (>= 512 KiB: N >= ~22,000 cones); smaller solves keep malloc's (reused) memory.
size_t arena_reserve_bytes(const Problem& problem) {
  const size_t rows = static_cast<size_t>(problem.num_cone_rows()), nnz = static_cast<size_t>(problem.G.nonZeros());
  const size_t blocks = static_cast<size_t>(problem.num_nonneg) + problem.soc_dims.size();
  const bool large = 8 * rows >= HugePageAllocator<double>::kMinBytes;
  return large ? 2 * (8 * 16 * rows + 28 * nnz + 128 * blocks) + (std::size_t{4} << 20) : 0;
}

// The Newton system's form (Settings::kkt_path, Auto: choose_kkt_path); the dense reference backend
// (tests) is neither.
KktPath kkt_path_of(const ScaledProblem& P, const Settings& settings) {
  if (settings.dense_reference_backend) return KktPath::Auto;
  return settings.kkt_path == KktPath::Auto ? choose_kkt_path(P) : settings.kkt_path;
}

std::unique_ptr<KktBackend> make_backend(const ScaledProblem& P, const Settings& settings, KktPath path) {
  if (settings.dense_reference_backend) return make_dense_backend(P, settings.static_regularization);
  return path == KktPath::FullKkt ? make_sparse_kkt_backend(P, settings.kkt_static_regularization)
                                  : make_cholmod_backend(P, settings.static_regularization);
}

// A result whose z and s (m entries, advised for huge pages like the arena) serve as the first iterate
// buffer: that storage is handed to the caller anyway, so a solve touches two m-vectors less of fresh
// memory; make_result unscales in place.
Result result_with_cone_storage(int m) {
  Result out;
  out.z.resize(m);
  out.s.resize(m);
  advise_huge_pages(out.z.data(), sizeof(double) * static_cast<size_t>(m));
  advise_huge_pages(out.s.data(), sizeof(double) * static_cast<size_t>(m));
  return out;
}

// The state of one solve, shared by the steps of the iteration. Members are declared in the order the
// solve needs them; the arena scope comes first so that it outlives every array carved from it.
class InteriorPointSolver {
 public:
  // warm (optional): start from that iterate instead of the initial point, counting iterations from
  // first_iteration; may_rebalance: stop for a re-centering of cones (rebalance.h) on the full KKT path.
  InteriorPointSolver(const Problem& problem, const Settings& settings, Clock::time_point t0,
                      const WarmStart* warm = nullptr, bool may_rebalance = false, int first_iteration = 0,
                      const std::vector<char>* boosted_cones = nullptr);
  InteriorPointSolver(const InteriorPointSolver&) = delete;
  InteriorPointSolver& operator=(const InteriorPointSolver&) = delete;
  Result run();
  // After run(): whether it stopped for a re-centering, the cones to boost and the iterate to continue
  // from (user's units), and what this solver's solves cost.
  bool rebalance_requested() const { return !plan_.empty(); }
  const std::vector<ConeBoost>& rebalance_plan() const { return plan_; }
  const WarmStart& exported_iterate() const { return exported_; }
  int iterations() const { return iter_; }
  int linear_solves() const { return kkt_.total_solves(); }
  int refinement_steps() const { return kkt_.total_refinements(); }

 private:
  bool plan_rebalance();
  WarmStart export_iterate() const;
  bool set_initial_point();
  Result initial_point_failed();
  void compute_residuals();
  Verdict check_termination();
  void remember_if_best();
  bool update_kkt();
  double newton_direction(double rtk, double factor, Dir& d, const double* u_or_minus_lambda, bool form_ds,
                          double cap);
  bool predictor();
  bool corrector();
  bool take_step();
  Result best_iterate_result(Status stop);
  Result finish(Status status, const Iterate& it, const IterateMetrics& m);
  void log_header() const;
  void log_iteration() const;

  const Clock::time_point t0_;
  const Settings& settings_;
  const HugeArenaScope arena_scope_;
  const ScaledProblem P_;
  const ConeLayout& K_;
  const int n_, p_, m_;
  const DataNorms norms_;
  const KktPath path_;  // kkt_path_of
  const std::unique_ptr<KktBackend> backend_;
  KktSystem kkt_;
  const DenseGroups* const groups_;  // the residual pass's 4-cone groups (termination.h)
  NtScaling W_;
  Result out_;
  WorkArena arena_;

  // Two iterate buffers: cur_ points to one, best_ (the fallback iterate) to either. The step is taken
  // in place unless cur_ is best_, then into the other buffer (no copy of the best iterate per iteration).
  Iterate bufs_[2];
  Iterate* cur_ = &bufs_[0];
  const Iterate* best_ = &bufs_[0];  // the start point until an iterate with finite residuals is seen
  IterateMetrics best_metrics_;
  double best_merit_ = kInf;

  HsdeResiduals r_;
  IterateMetrics met_;  // of cur_
  // The Newton solves: d1 of K d1 = [-c; b; h] (x1_, y1_, z1_), d2 of the direction's system (x2_, y2_,
  // z2_) with right-hand side (qx_, qy_, qz_), and den_, the (tau, kappa) row's denominator of dtau.
  Eigen::VectorXd x1_, y1_, x2_, y2_, qx_, qy_;
  Eigen::Map<Eigen::VectorXd> z1_, z2_, qz_;
  Eigen::Map<Eigen::VectorXd> u_;  // lambda \ rc of the corrector
  double den_ = 0.0;
  Dir aff_, cmb_;   // predictor and corrector directions (buffers reused across iterations)
  DirBuffers db_;   // their m-sized parts (WorkSlot)
  double sigma_ = 0.0;  // the centering parameter, from the predictor's step

  int iter_ = 0;
  double last_step_ = 0.0;
  // After a step, r_, W_ and qz_ already hold cur_'s residuals, NT scaling and predictor right-hand
  // side (taken in the step's pass; scaling_ok_: whether the scaling exists).
  bool step_pass_done_ = false, scaling_ok_ = false;
  std::FILE* const log_;
  const WarmStart* const warm_;
  const bool may_rebalance_;
  const std::vector<char>* const boosted_cones_;  // per cone: re-centered already (null: none)
  std::vector<ConeBoost> plan_;
  WarmStart exported_;
};

InteriorPointSolver::InteriorPointSolver(const Problem& problem, const Settings& settings, Clock::time_point t0,
                                         const WarmStart* warm, bool may_rebalance, int first_iteration,
                                         const std::vector<char>* boosted_cones)
    : t0_(t0),
      settings_(settings),
      arena_scope_(arena_reserve_bytes(problem)),
      P_(equilibrate(problem, settings.equilibrate ? kEquilibrationPasses : 0)),
      K_(P_.cones),
      n_(problem.num_variables()),
      p_(problem.num_equalities()),
      m_(problem.num_cone_rows()),
      norms_{problem.b.norm(), problem.h.norm(), problem.c.norm()},
      path_(kkt_path_of(P_, settings)),
      backend_(make_backend(P_, settings, path_)),
      kkt_(P_, *backend_, settings.refinement_steps),
      groups_(backend_->dense_groups()),
      out_(result_with_cone_storage(m_)),
      arena_(m_, kNumSlots),
      bufs_{Iterate(out_.z.data(), out_.s.data(), m_), Iterate(arena_.slot(kIterateZ), arena_.slot(kIterateS), m_)},
      r_(arena_.slot(kRz), m_),
      z1_(arena_.map(kZ1)),
      z2_(arena_.map(kZBuffer)),
      qz_(arena_.map(kQz)),
      u_(arena_.map(kSBuffer)),
      db_{arena_.map(kZBuffer), arena_.map(kSBuffer), arena_.map(kZBuffer), arena_.map(kSBuffer)},
      iter_(first_iteration),
      log_(settings.log_file ? settings.log_file : stdout),
      warm_(warm),
      // Only the full KKT path: the normal equations serve the CCP, whose cones never get there
      // (and whose results stay bit-identical).
      may_rebalance_(may_rebalance && path_ == KktPath::FullKkt),
      boosted_cones_(boosted_cones) {}

Result InteriorPointSolver::run() {
  if (!set_initial_point()) return initial_point_failed();
  log_header();
  Status stop = Status::MaxIterations;
  for (;; ++iter_) {
    compute_residuals();
    const Verdict verdict = check_termination();
    if (verdict != Verdict::Continue) return finish(status_of(verdict), *cur_, met_);
    remember_if_best();
    if (iter_ >= settings_.max_iterations) break;
    if (may_rebalance_ && plan_rebalance()) {
      exported_ = export_iterate();  // before any result is made: make_result unscales into cur_'s storage
      return Result{};
    }
    if (!update_kkt() || !predictor() || !corrector() || !take_step()) {
      stop = Status::NumericalError;
      break;
    }
  }
  return best_iterate_result(stop);
}

// The initial point (ECOS / CVXOPT conelp) with W = I: x the least-squares primal point, s = h - G x and
// z from the dual least-squares system, each shifted into the cone, then balanced (kStartBalance).
bool InteriorPointSolver::set_initial_point() {
  set_identity_scaling(K_, W_);
  Iterate& start = *cur_;
  if (warm_) {  // into the scaled space: x~ = x / D, y~ = y / E_A, s~ = E_G s, z~ = z / E_G
    start.x = warm_->x.cwiseQuotient(P_.D);
    start.y = warm_->y.cwiseQuotient(P_.EA);
    for_each_block(P_, [&](int i0, int i1, double eg) {
      for (int i = i0; i < i1; ++i) {
        start.s[i] = eg * warm_->s[i];
        start.z[i] = warm_->z[i] / eg;
      }
    });
    start.tau = warm_->tau;
    start.kappa = warm_->kappa;
    return true;
  }
  const Eigen::VectorXd zero_n = Eigen::VectorXd::Zero(n_), zero_p = Eigen::VectorXd::Zero(p_);
  Eigen::VectorXd unused_x, unused_y;
  if (!kkt_.factor(W_) || !kkt_.solve(zero_n, P_.b, P_.h, start.x, unused_y, z1_)) return false;
  start.s = -z1_;  // G x - z = h  =>  s = h - G x = -z (least-squares primal point)
  shift_into_cone(K_, start.s);
  qz_.setZero();  // the zero right-hand side (qz is overwritten by the first predictor)
  if (!kkt_.solve(-P_.c, zero_p, qz_, unused_x, start.y, z1_)) return false;
  start.z = z1_;
  shift_into_cone(K_, start.z);
  // Both strictly inside now (shift_into_cone), so s'z > 0, e's > 0 and e'z > 0.
  const double sz0 = start.s.dot(start.z), es0 = identity_dot(K_, start.s), ez0 = identity_dot(K_, start.z);
  if (sz0 > 0.0 && es0 > 0.0 && ez0 > 0.0 && std::isfinite(sz0)) {
    add_identity(K_, kStartBalance * sz0 / ez0, start.s);
    add_identity(K_, kStartBalance * sz0 / es0, start.z);
  }
  start.tau = 1.0;
  start.kappa = 1.0;
  return true;
}

Result InteriorPointSolver::initial_point_failed() {
  Iterate& empty = bufs_[0];
  empty.x.setZero(n_);
  empty.y.setZero(p_);
  empty.z.setZero();
  empty.s.setZero();
  empty.tau = empty.kappa = 1.0;
  iter_ = 0;
  return finish(Status::NumericalError, empty, IterateMetrics{});
}

// The residuals of cur_ (unless the step's pass took them).
void InteriorPointSolver::compute_residuals() {
  if (!step_pass_done_) hsde_residuals(P_, cur_->x, cur_->y, cur_->z, cur_->s, cur_->tau, cur_->kappa, r_, groups_);
}

// cur_'s objectives, relative residuals and certificates, logged, and the verdict at full accuracy.
Verdict InteriorPointSolver::check_termination() {
  met_ = evaluate_iterate(P_, norms_, r_, cur_->x, cur_->y, cur_->tau, cur_->kappa);
  log_iteration();
  return socp::check_termination(met_, settings_.feastol, settings_.abstol, settings_.reltol);
}

// The fallback at reduced accuracy is the iterate of least merit with finite residuals.
void InteriorPointSolver::remember_if_best() {
  if (!std::isfinite(met_.pres) || !std::isfinite(met_.dres)) return;
  const double mer = merit(met_);
  if (mer < best_merit_) {
    best_merit_ = mer;
    best_ = cur_;  // now protected from in-place steps
    best_metrics_ = met_;
  }
}

// KKT update: cur_'s NT scaling and the predictor's z right-hand side qz (unless the step's pass took
// them), the factorization, which also takes qz's reduction (kkt.h: qz is not written again until the
// predictor's solve), and K d1 = [-c; b; h] with the denominator of dtau.
bool InteriorPointSolver::update_kkt() {
  const VecIn qz_in(qz_);
  if (!step_pass_done_) scaling_ok_ = compute_nt_scaling_and_affine_rhs(K_, cur_->s, cur_->z, r_.rz, W_, qz_);
  step_pass_done_ = false;
  if (!scaling_ok_ || !kkt_.factor(W_, &qz_in)) return false;
  if (!kkt_.solve(-P_.c, P_.b, P_.h, x1_, y1_, z1_)) return false;
  den_ = -cur_->kappa / cur_->tau + P_.c.dot(x1_) + P_.b.dot(y1_) + P_.h.dot(z1_);
  return true;
}

// One Newton direction from its z right-hand side qz_ (u = lambda \ rc, built by the caller), rtk and
// the residual factor (1 - sigma); returns the largest step keeping lambda + t dss, lambda + t dzs, tau
// and kappa feasible (-1 on failure). Steps beyond cap do not matter (the predictor uses min(1, step),
// the corrector min(0.99 step, 1)), so the step search is capped there.
double InteriorPointSolver::newton_direction(double rtk, double factor, Dir& d, const double* u_or_minus_lambda,
                                             bool form_ds, double cap) {
  const double tau = cur_->tau, kappa = cur_->kappa;
  qx_ = -factor * r_.rx;
  qy_ = -factor * r_.ry;
  if (!kkt_.solve(qx_, qy_, qz_, x2_, y2_, z2_)) return -1.0;
  const double qt = -factor * r_.rt;
  d.dtau = (qt - rtk / tau - P_.c.dot(x2_) - P_.b.dot(y2_) - P_.h.dot(z2_)) / den_;
  d.dx = x2_ + d.dtau * x1_;
  d.dy = y2_ + d.dtau * y1_;
  // dz = z2 + dtau z1, dzs = W dz, dss = u - dzs, ds = W dss, and the cone step bound, in one pass.
  // The predictor (form_ds false) keeps dzs, dss for the corrector; the corrector keeps dz, ds.
  double a = finish_direction(K_, W_, z2_, z1_, d.dtau, u_or_minus_lambda, db_.dz, db_.dzs, db_.dss,
                              form_ds ? db_.ds.data() : nullptr, cap, form_ds, !form_ds);
  d.dkappa = (rtk - kappa * d.dtau) / tau;
  if (!std::isfinite(d.dtau) || !std::isfinite(d.dkappa)) return -1.0;
  if (d.dtau < 0.0) a = std::min(a, -tau / d.dtau);
  if (d.dkappa < 0.0) a = std::min(a, -kappa / d.dkappa);
  return a;
}

// Predictor (affine scaling): rc = -lambda o lambda (u = -lambda), rtk = -tau kappa, sigma = 0; its
// step sets the centering sigma_. Its ds is not needed (only dss, dzs, dtau, dkappa enter the corrector).
bool InteriorPointSolver::predictor() {
  const double step_aff = newton_direction(-cur_->tau * cur_->kappa, 1.0, aff_, nullptr, false, 1.0);
  if (!(step_aff >= 0.0)) return false;
  const double alpha_aff = std::min(1.0, step_aff);
  sigma_ = std::clamp(std::pow(1.0 - alpha_aff, 3), kSigmaMin, 1.0);
  return true;
}

// Corrector (combined direction): rc = -lambda o lambda - (W^{-1} ds_a) o (W dz_a) + sigma mu e, and
// the step length alpha (last_step_) within kStepFraction of the boundary.
bool InteriorPointSolver::corrector() {
  const double tau = cur_->tau, kappa = cur_->kappa, sigma = sigma_, mu = met_.mu;
  corrector_rhs_z(K_, W_, db_.dss, db_.dzs, sigma * mu, r_.rz, 1.0 - sigma, u_, qz_);  // the predictor's dss, dzs
  const double rtk = -tau * kappa - aff_.dtau * aff_.dkappa + sigma * mu;
  const double alpha_max = newton_direction(rtk, 1.0 - sigma, cmb_, u_.data(), true, 2.0 / kStepFraction);
  if (!(alpha_max >= 0.0)) return false;
  last_step_ = std::min(kStepFraction * alpha_max, 1.0);
  return last_step_ > kMinStep;  // else stalled
}

// The step in place, or into the other buffer when cur_ is the protected best iterate (same arithmetic);
// z and s in one pass with their finiteness check, the new iterate's residuals, NT scaling and
// predictor right-hand side (the next iteration's; discarded if the step is not finite). The current W_
// and qz_ are dead here (the corrector's solve and direction are done).
bool InteriorPointSolver::take_step() {
  const double alpha = last_step_;
  Iterate& nxt = cur_ == best_ ? bufs_[cur_ == &bufs_[0] ? 1 : 0] : *cur_;
  nxt.x = cur_->x + alpha * cmb_.dx;
  nxt.y = cur_->y + alpha * cmb_.dy;
  nxt.tau = cur_->tau + alpha * cmb_.dtau;
  nxt.kappa = cur_->kappa + alpha * cmb_.dkappa;
  const ConeStep step{cur_->z.data(), cur_->s.data(), db_.dz.data(), db_.ds.data(), alpha};
  const bool zs_finite = step_residuals_and_scaling(P_, nxt.x, nxt.y, step, nxt.z, nxt.s, nxt.tau, nxt.kappa, r_,
                                                    W_, qz_, scaling_ok_, groups_);
  step_pass_done_ = true;
  cur_ = &nxt;
  return cur_->x.allFinite() && cur_->y.allFinite() && zs_finite && std::isfinite(cur_->tau) &&
         std::isfinite(cur_->kappa);
}

// The cones of dimension 2 .. kRebalanceMaxDim whose relative margin is below kRebalanceMargin, each
// with its half-angle boost (rebalance.h); true if there is one. Relative margins and the NT point do
// not depend on the per-cone equilibration scale, so the boosts computed here are the user-space ones.
bool InteriorPointSolver::plan_rebalance() {
  const double* s = cur_->s.data();
  const double* z = cur_->z.data();
  for (int j = 0; j < K_.num_soc(); ++j) {
    const int q = K_.soc_dims[j], o = K_.soc_offsets[j];
    if (q < 2 || q > kRebalanceMaxDim || (boosted_cones_ && (*boosted_cones_)[j]) ||
        !(relative_margin(s + o, z + o, q) < kRebalanceMargin))
      continue;
    ConeBoost b;
    if (!half_angle_boost(s + o, z + o, q, b)) continue;
    b.cone = j;
    b.offset = o;
    plan_.push_back(std::move(b));
  }
  if (settings_.verbose)
    for (const ConeBoost& b : plan_)
      std::fprintf(log_, "rebalance: cone %d (dim %d) relative margin %.2e, boost e^theta = %.3g; restart\n", b.cone,
                   b.dim, relative_margin(s + b.offset, z + b.offset, b.dim), std::exp(b.theta));
  return !plan_.empty();
}

WarmStart InteriorPointSolver::export_iterate() const {
  WarmStart w;
  w.x = P_.D.cwiseProduct(cur_->x);
  w.y = P_.EA.cwiseProduct(cur_->y);
  w.s.resize(m_);
  w.z.resize(m_);
  for_each_block(P_, [&](int i0, int i1, double eg) {
    for (int i = i0; i < i1; ++i) {
      w.s[i] = cur_->s[i] / eg;
      w.z[i] = eg * cur_->z[i];
    }
  });
  w.tau = cur_->tau;
  w.kappa = cur_->kappa;
  return w;
}

// No full-accuracy verdict: the best iterate at reduced accuracy, else the reason (stop) with the best
// iterate (numerical trouble) or the last one (iteration limit).
Result InteriorPointSolver::best_iterate_result(Status stop) {
  if (best_merit_ < kInf &&
      meets_optimality(best_metrics_, settings_.feastol_inacc, settings_.abstol_inacc, settings_.reltol_inacc))
    return finish(Status::Inaccurate, *best_, best_metrics_);
  if (stop == Status::NumericalError && best_merit_ < kInf)
    return finish(Status::NumericalError, *best_, best_metrics_);
  return finish(stop, stop == Status::MaxIterations ? *cur_ : *best_,
                stop == Status::MaxIterations ? met_ : best_metrics_);
}

Result InteriorPointSolver::finish(Status status, const Iterate& it, const IterateMetrics& m) {
  Result r = make_result(out_, status, P_, it, m, iter_);
  r.solve_time_s = std::chrono::duration<double>(Clock::now() - t0_).count();
  r.linear_solves = kkt_.total_solves();
  r.refinement_steps = kkt_.total_refinements();
  return r;
}

void InteriorPointSolver::log_header() const {
  if (settings_.verbose)
    std::fprintf(log_, "%4s %14s %14s %9s %9s %9s %9s %9s %8s %4s\n", "it", "pcost", "dcost", "gap", "pres", "dres",
                 "kap/tau", "mu", "step", "ref");
}

void InteriorPointSolver::log_iteration() const {
  if (settings_.verbose)
    std::fprintf(log_, "%4d %+14.7e %+14.7e %9.2e %9.2e %9.2e %9.2e %9.2e %8.4f %4d\n", iter_, met_.pcost, met_.dcost,
                 met_.gap, met_.pres, met_.dres, met_.kappa / met_.tau, met_.mu, last_step_, kkt_.total_refinements());
}

}  // namespace

namespace {
// max(0, -min over blocks of u_i (orthant) and u0 - ||u1|| (cones)): how far u is outside K.
double cone_distance(const Problem& P, const Eigen::VectorXd& u) {
  double d = 0.0;
  for (int i = 0; i < P.num_nonneg; ++i) d = std::max(d, -u[i]);
  int o = P.num_nonneg;
  for (int q : P.soc_dims) {
    d = std::max(d, -(u[o] - (q > 1 ? u.segment(o + 1, q - 1).norm() : 0.0)));
    o += q;
  }
  return d;
}

// Result::certificate_residual from the returned vectors and the user's data.
void set_certificate_residual(const Problem& P, Result& r) {
  r.certificate_residual = 0.0;
  if (r.status == Status::PrimalInfeasible) {
    Eigen::VectorXd g = P.G.transpose() * r.z;
    if (P.num_equalities() > 0) g += P.A.transpose() * r.y;
    const double obj = (P.num_equalities() > 0 ? P.b.dot(r.y) : 0.0) + P.h.dot(r.z);
    const double res = std::max(P.num_variables() > 0 ? g.lpNorm<Eigen::Infinity>() : 0.0, cone_distance(P, r.z));
    r.certificate_residual = obj < 0.0 ? res / -obj : kInf;
  } else if (r.status == Status::DualInfeasible) {
    const double ax = P.num_equalities() > 0 ? (P.A * r.x).lpNorm<Eigen::Infinity>() : 0.0;
    const double gs = P.num_cone_rows() > 0 ? (P.G * r.x + r.s).lpNorm<Eigen::Infinity>() : 0.0;
    const double obj = P.c.dot(r.x);
    r.certificate_residual = obj < 0.0 ? std::max({ax, gs, cone_distance(P, r.s)}) / -obj : kInf;
  }
  if (!std::isfinite(r.certificate_residual)) r.certificate_residual = kInf;
}

// The iteration with up to kMaxRebalances re-centerings (rebalance.h): each one a warm restart on the
// problem with the flagged cones boosted, the iterate carried over. A result of a boosted problem is
// mapped back into the user's coordinates and its status and residuals are those of the user's
// problem: "solved" only if its own residuals and gap meet the tolerances (else "inaccurate" if they
// meet the reduced ones, else numerical error).
Result run_with_rebalancing(const Problem& problem, const Settings& settings, Clock::time_point t0) {
  std::vector<std::vector<ConeBoost>> rounds;
  std::vector<char> boosted_cones(problem.soc_dims.size(), 0);
  Problem boosted;
  WarmStart warm;
  int first_iteration = 0, solves = 0, refinements = 0;
  for (;;) {
    const Problem& current = rounds.empty() ? problem : boosted;
    InteriorPointSolver solver(current, settings, t0, rounds.empty() ? nullptr : &warm,
                               static_cast<int>(rounds.size()) < kMaxRebalances, first_iteration, &boosted_cones);
    Result r = solver.run();
    if (solver.rebalance_requested()) {
      const std::vector<ConeBoost>& plan = solver.rebalance_plan();
      warm = solver.exported_iterate();
      for (const ConeBoost& b : plan) {  // s' = B s, z' = B^{-T} z
        boosted_cones[static_cast<size_t>(b.cone)] = 1;
        apply_boost(b.axis, -b.theta, warm.s.data() + b.offset, b.dim);
        apply_boost(b.axis, +b.theta, warm.z.data() + b.offset, b.dim);
      }
      boosted = boosted_problem(current, plan);
      rounds.push_back(plan);
      first_iteration = solver.iterations();
      solves += solver.linear_solves();
      refinements += solver.refinement_steps();
      continue;
    }
    r.linear_solves += solves;
    r.refinement_steps += refinements;
    if (rounds.empty()) return r;
    for (auto it = rounds.rbegin(); it != rounds.rend(); ++it) unboost_cone_vectors(*it, r.s, r.z);
    if (r.status == Status::Solved || r.status == Status::Inaccurate || r.status == Status::NumericalError ||
        r.status == Status::MaxIterations) {
      const IterateMetrics m = user_space_metrics(problem, r.x, r.y, r.z, r.s);
      r.primal_objective = m.pcost;
      r.dual_objective = m.dcost;
      set_residuals(r, m);
      if (r.status == Status::Solved || r.status == Status::Inaccurate) {
        if (meets_optimality(m, settings.feastol, settings.abstol, settings.reltol))
          r.status = Status::Solved;
        else if (meets_optimality(m, settings.feastol_inacc, settings.abstol_inacc, settings.reltol_inacc))
          r.status = Status::Inaccurate;
        else
          r.status = Status::NumericalError;
      }
      if (settings.verbose)
        std::fprintf(settings.log_file ? settings.log_file : stdout,
                     "rebalanced result in the original coordinates: pres %.2e dres %.2e gap %.2e relgap %.2e\n",
                     m.pres, m.dres, m.gap, m.relgap);
    }
    return r;
  }
}
}  // namespace

Result solve(const Problem& problem, const Settings& settings) {
  const auto t0 = Clock::now();
  problem.validate();
  settings.validate();
  // Dependent equality rows (presolve.h): dropped if consistent, a certificate of primal infeasibility
  // if not. A full-rank A (and p = 0, the CCP shape) goes to the solver untouched.
  const EqualityPresolve pre = presolve_equalities(problem);
  if (pre.inconsistent) {
    if (settings.verbose)
      std::fprintf(settings.log_file ? settings.log_file : stdout,
                   "presolve: dependent equality rows with inconsistent right-hand sides: primal infeasible\n");
    Result r;
    r.status = Status::PrimalInfeasible;
    r.x = Eigen::VectorXd::Zero(problem.num_variables());
    r.y = pre.y_certificate;  // A'y = 0, b'y = -1, z = 0
    r.z = Eigen::VectorXd::Zero(problem.num_cone_rows());
    r.s = Eigen::VectorXd::Zero(problem.num_cone_rows());
    r.primal_objective = r.dual_objective = kInf;
    r.primal_residual = r.dual_residual = 0.0;
    r.gap = r.relative_gap = 0.0;
    set_certificate_residual(problem, r);
    r.solve_time_s = std::chrono::duration<double>(Clock::now() - t0).count();
    return r;
  }
  if (pre.reduced) {
    Problem reduced = problem;
    const int k = static_cast<int>(pre.kept.size());
    if (settings.verbose)
      std::fprintf(settings.log_file ? settings.log_file : stdout,
                   "presolve: %d of %d equality rows are dependent (consistent), removed\n",
                   problem.num_equalities() - k, problem.num_equalities());
    Eigen::SparseMatrix<double, Eigen::RowMajor> Ar = problem.A;
    std::vector<Eigen::Triplet<double>> tr;
    reduced.b.resize(k);
    for (int i = 0; i < k; ++i) {
      reduced.b[i] = problem.b[pre.kept[i]];
      for (Eigen::SparseMatrix<double, Eigen::RowMajor>::InnerIterator e(Ar, pre.kept[i]); e; ++e)
        tr.emplace_back(i, static_cast<int>(e.col()), e.value());
    }
    reduced.A.resize(k, problem.num_variables());
    reduced.A.setFromTriplets(tr.begin(), tr.end());
    Result r = run_with_rebalancing(reduced, settings, t0);
    // The dropped rows' multipliers are 0: A'y and b'y are those of the reduced problem.
    Eigen::VectorXd y = Eigen::VectorXd::Zero(problem.num_equalities());
    for (int i = 0; i < k; ++i) y[pre.kept[i]] = r.y[i];
    r.y = std::move(y);
    set_certificate_residual(problem, r);
    r.solve_time_s = std::chrono::duration<double>(Clock::now() - t0).count();
    return r;
  }
  Result r = run_with_rebalancing(problem, settings, t0);
  set_certificate_residual(problem, r);
  return r;
}

}  // namespace scantwin::socp
