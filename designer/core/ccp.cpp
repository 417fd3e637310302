#include "designer/core/ccp.h"

#include <Eigen/SparseCore>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "designer/socp/solver.h"
#include "twin/format.h"

namespace scantwin::designer {

const char* to_string(CcpOutcome outcome) {
  return enum_name(outcome, {"feasible", "infeasible", "solver_failure"});
}

namespace {

// One cone: t = t0 + tr rho + te eta  >=  || (u1, u2) ||, u1 = u1c (constant), u2 = u2r rho + u2e eta.
struct Cone3 {
  double t0, tr, te;
  double u1c;
  double u2r, u2e;
};

// Re(q * v) for v = v0 + rho vr + eta ve, q = conj(u0)/|u0|.
void linearize(cdouble v0, cdouble vr, cdouble ve, cdouble u0, Cone3& c) {
  const double mag = std::abs(u0);
  if (!(mag > 0.0) || !std::isfinite(mag))
    throw std::logic_error("CCP: linearization point gives |v| = 0 (cannot linearize eqs. 26-28)");
  const cdouble q = std::conj(u0) / mag;
  c.t0 = (q * v0).real();
  c.tr = (q * vr).real();
  c.te = (q * ve).real();
}

// G of a CCP subproblem (m x 2) assembled column by column in row order, straight into compressed
// storage (no triplet sort: this runs for every CCP step and every constraint-generation round).
struct TwoColumnBuilder {
  std::vector<int> rows[2];
  std::vector<double> vals[2];
  void reserve(std::size_t n) {
    for (int c = 0; c < 2; ++c) { rows[c].reserve(n); vals[c].reserve(n); }
  }
  void put(int row, int col, double v) {  // rows must come in increasing order per column
    if (v == 0.0) return;
    rows[col].push_back(row);
    vals[col].push_back(v);
  }
  void assemble(Eigen::SparseMatrix<double>& G, Eigen::Index m) const {
    G.resize(m, 2);
    G.reserve(static_cast<Eigen::Index>(rows[0].size() + rows[1].size()));
    for (int c = 0; c < 2; ++c) {
      G.startVec(c);
      for (std::size_t i = 0; i < rows[c].size(); ++i) G.insertBack(rows[c][i], c) = vals[c][i];
    }
    G.finalize();
  }
};

}  // namespace

Subproblem build_ccp_subproblem(const DesignGrid& g, double alpha, double rho_prev, double eta_prev,
                                const Options& options) {
  if (!(alpha >= 0.0) || !std::isfinite(alpha)) throw std::invalid_argument("build_ccp_subproblem: alpha must be >= 0");
  const double w0 = g.omega_rad_s;
  const double m1 = 1.0 + options.constraint_margin;
  std::vector<Cone3> cones;
  Subproblem sp;
  cones.reserve(3 * g.size());
  for (std::size_t k = 0; k < g.size(); ++k) {
    const double w = g.w_rad_s[k];
    const double a = w0 * w0 - w * w, b = 2.0 * w0 * w;
    const cdouble L0 = g.L0[k];
    const cdouble jb(0.0, b);
    // v19 = L0 F_n(rho) + F_d(eta) = (1 + L0) a + rho (j b L0) + eta (j b)
    const cdouble v19_0 = (1.0 + L0) * a, v19_r = jb * L0, v19_e = jb;
    const cdouble u19 = v19_0 + rho_prev * v19_r + eta_prev * v19_e;
    const double W = alpha * g.d[k];  // eq. 12
    if (W > 0.0) {  // eq. 26 (eq. 19 is vacuous where |W_S| = 0)
      Cone3 c{};
      linearize(v19_0, v19_r, v19_e, u19, c);
      c.u1c = m1 * W * a;
      c.u2r = 0.0;
      c.u2e = m1 * W * b;
      cones.push_back(c);
      sp.cones.push_back({19, k});
    }
    {  // eq. 27: r_m |F_d| <= Re(q (L0 F_n + sigma F_d))
      const cdouble v0 = (L0 + g.sigma) * a, vr = jb * L0, ve = jb * g.sigma;
      Cone3 c{};
      linearize(v0, vr, ve, v0 + rho_prev * vr + eta_prev * ve, c);
      c.u1c = m1 * g.r_m * a;
      c.u2r = 0.0;
      c.u2e = m1 * g.r_m * b;
      cones.push_back(c);
      sp.cones.push_back({20, k});
    }
    if (g.lambda[k] > 0.0) {  // eq. 28: lambda |L0| |F_n(rho)| <= Re(q v19)
      const double lam = g.lambda[k] * std::abs(L0);
      Cone3 c{};
      linearize(v19_0, v19_r, v19_e, u19, c);
      c.u1c = m1 * lam * a;
      c.u2r = m1 * lam * b;
      c.u2e = 0.0;
      cones.push_back(c);
      sp.cones.push_back({21, k});
    }
  }

  socp::Problem& p = sp.problem;
  const int n_lin = 3;
  const int m = n_lin + 3 * static_cast<int>(cones.size());
  p.c = Eigen::Vector2d(-1.0, 0.0);  // minimize -rho
  p.A.resize(0, 2);
  p.b.resize(0);
  p.h = Eigen::VectorXd::Zero(m);
  p.num_nonneg = n_lin;
  p.soc_dims.assign(cones.size(), 3);
  TwoColumnBuilder G;
  G.reserve(2 + 2 * cones.size());
  // eq. 22 as G x <= h: -eta <= 0; -rho + beta eta <= 0; rho <= 1.
  G.put(0, 1, -1.0);
  G.put(1, 0, -1.0);
  G.put(1, 1, g.beta);
  G.put(2, 0, 1.0);
  p.h(2) = 1.0;
  int row = n_lin;
  for (const Cone3& c : cones) {
    // s = h - G x in Q^3: s0 = t0 + tr rho + te eta, s1 = u1c, s2 = u2r rho + u2e eta.
    const double big = std::max({std::abs(c.t0), std::abs(c.tr), std::abs(c.te), std::abs(c.u1c), std::abs(c.u2r),
                                 std::abs(c.u2e)});
    const double s = big > 0.0 ? 1.0 / big : 1.0;  // one positive factor per cone keeps it a cone
    p.h(row) = s * c.t0;
    G.put(row, 0, -s * c.tr);
    G.put(row, 1, -s * c.te);
    p.h(row + 1) = s * c.u1c;
    p.h(row + 2) = 0.0;
    G.put(row + 2, 0, -s * c.u2r);
    G.put(row + 2, 1, -s * c.u2e);
    row += 3;
  }
  G.assemble(p.G, m);
  return sp;
}

namespace {

// Slack s0 - ||(s1, s2)|| of every 3-dim cone of a CCP subproblem at x (s = h - G x).
std::vector<double> cone_slacks(const socp::Problem& p, const Eigen::Vector2d& x) {
  const Eigen::VectorXd s = p.h - p.G * x;
  const std::size_t J = p.soc_dims.size();
  std::vector<double> out(J);
  for (std::size_t j = 0; j < J; ++j) {
    const Eigen::Index r = p.num_nonneg + 3 * static_cast<Eigen::Index>(j);
    out[j] = s(r) - std::hypot(s(r + 1), s(r + 2));
  }
  return out;
}

// The linear rows and the cones `keep` (sorted) of a CCP subproblem.
socp::Problem restrict_to(const socp::Problem& full, const std::vector<std::size_t>& keep) {
  socp::Problem p;
  p.c = full.c;
  p.A = full.A;
  p.b = full.b;
  p.num_nonneg = full.num_nonneg;
  p.soc_dims.assign(keep.size(), 3);
  const Eigen::Index m = full.num_nonneg + 3 * static_cast<Eigen::Index>(keep.size());
  p.h.resize(m);
  std::vector<Eigen::Index> rows;
  rows.reserve(static_cast<std::size_t>(m));
  for (Eigen::Index r = 0; r < full.num_nonneg; ++r) rows.push_back(r);
  for (std::size_t j : keep)
    for (int q = 0; q < 3; ++q) rows.push_back(full.num_nonneg + 3 * static_cast<Eigen::Index>(j) + q);
  std::vector<Eigen::Index> new_row(static_cast<std::size_t>(full.h.size()), -1);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    new_row[static_cast<std::size_t>(rows[i])] = static_cast<Eigen::Index>(i);
    p.h(static_cast<Eigen::Index>(i)) = full.h(rows[i]);
  }
  TwoColumnBuilder G;
  G.reserve(rows.size());
  for (int col = 0; col < full.G.outerSize(); ++col)
    for (Eigen::SparseMatrix<double>::InnerIterator it(full.G, col); it; ++it)
      if (new_row[static_cast<std::size_t>(it.row())] >= 0)
        G.put(static_cast<int>(new_row[static_cast<std::size_t>(it.row())]), col, it.value());
  G.assemble(p.G, m);
  return p;
}

}  // namespace

bool rho_one_face(const socp::Problem& p, double eta_start, double& eta_lo, double& eta_hi) {
  if (p.G.cols() != 2 || p.A.rows() != 0)
    throw std::invalid_argument("rho_one_face: not a CCP subproblem (variables (rho, eta), no equality rows)");
  const Eigen::Index m = p.h.size();
  Eigen::VectorXd s0 = p.h, s1 = Eigen::VectorXd::Zero(m);  // s(1, eta) = s0 + eta s1
  for (int col = 0; col < p.G.outerSize(); ++col)
    for (Eigen::SparseMatrix<double>::InnerIterator it(p.G, col); it; ++it)
      (col == 0 ? s0 : s1)(it.row()) -= it.value();
  double lo = -std::numeric_limits<double>::infinity(), hi = std::numeric_limits<double>::infinity();
  const double e0 = eta_start;
  auto cut_linear = [&](double pp, double qq) {  // pp + qq eta >= 0, with pp + qq e0 > 0
    if (qq > 0.0) lo = std::max(lo, -pp / qq);
    else if (qq < 0.0) hi = std::min(hi, -pp / qq);
  };
  for (Eigen::Index r = 0; r < p.num_nonneg; ++r) {
    const double pp = s0(r), qq = s1(r);
    if (qq == 0.0 && std::abs(pp) <= 1e-12) continue;  // the row rho <= 1: zero on the whole face
    if (!(pp + qq * e0 > 0.0)) return false;
    cut_linear(pp, qq);
  }
  for (std::size_t j = 0; j < p.soc_dims.size(); ++j) {
    if (p.soc_dims[j] != 3) throw std::invalid_argument("rho_one_face: CCP subproblems have 3-dim cones only");
    const Eigen::Index r = p.num_nonneg + 3 * static_cast<Eigen::Index>(j);
    const double p0 = s0(r), q0 = s1(r), p1 = s0(r + 1), q1 = s1(r + 1), p2 = s0(r + 2), q2 = s1(r + 2);
    // s in Q^3  <=>  s_0 >= 0 and f(eta) = s_0^2 - s_1^2 - s_2^2 = fa eta^2 + fb eta + fc >= 0.
    const double fa = q0 * q0 - q1 * q1 - q2 * q2, fb = 2.0 * (p0 * q0 - p1 * q1 - p2 * q2),
                 fc = p0 * p0 - p1 * p1 - p2 * p2;
    if (!((fa * e0 + fb) * e0 + fc > 0.0) || !(p0 + q0 * e0 > 0.0)) return false;
    // Along the line s_0 cannot change sign without passing f <= 0, so this cone's part of the face is
    // the interval around e0 between the roots of f nearest to it.
    if (fa == 0.0) {
      cut_linear(fc, fb);
      continue;
    }
    const double disc = fb * fb - 4.0 * fa * fc;
    if (disc < 0.0) continue;  // f > 0 everywhere (fa > 0)
    const double qr = -0.5 * (fb + std::copysign(std::sqrt(disc), fb));  // stable roots qr / fa, fc / qr
    double r1 = qr / fa, r2 = qr != 0.0 ? fc / qr : r1;
    if (r1 > r2) std::swap(r1, r2);
    if (r2 <= e0) lo = std::max(lo, r2);
    else if (r1 >= e0) hi = std::min(hi, r1);
    else { lo = std::max(lo, r1); hi = std::min(hi, r2); }
  }
  if (!std::isfinite(lo) || !std::isfinite(hi) || !(lo < e0 && e0 < hi)) return false;
  eta_lo = lo;
  eta_hi = hi;
  return true;
}

namespace {

// Solves a CCP subproblem by constraint generation (see ccp.h); iterations and time are summed.
socp::Result solve_by_constraint_generation(const socp::Problem& full, const Eigen::Vector2d& x_prev,
                                            const socp::Settings& settings) {
  constexpr double kAddBelow = 1e-7;  // slack on unit-scaled cones that counts as touching
  const std::size_t J = full.soc_dims.size();
  const std::size_t start = std::max<std::size_t>(32, J / 20);
  if (J <= 2 * start) return socp::solve(full, settings);
  std::vector<double> slack = cone_slacks(full, x_prev);
  std::vector<std::size_t> order(J);
  for (std::size_t j = 0; j < J; ++j) order[j] = j;
  std::nth_element(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(start), order.end(),
                   [&](std::size_t a, std::size_t b) { return slack[a] < slack[b]; });
  std::vector<char> in(J, 0);
  for (std::size_t i = 0; i < start; ++i) in[order[i]] = 1;
  int iterations = 0;
  double time_s = 0.0;
  for (int round = 0; round < 20; ++round) {
    std::vector<std::size_t> keep;
    for (std::size_t j = 0; j < J; ++j)
      if (in[j]) keep.push_back(j);
    socp::Result r = socp::solve(restrict_to(full, keep), settings);
    iterations += r.iterations;
    time_s += r.solve_time_s;
    if (r.status == socp::Status::PrimalInfeasible) {  // a relaxation is infeasible: so is the full problem
      r.iterations = iterations;
      r.solve_time_s = time_s;
      return r;
    }
    if (r.status != socp::Status::Solved) break;  // fall back to the full subproblem
    slack = cone_slacks(full, Eigen::Vector2d(r.x(0), r.x(1)));
    std::size_t added = 0;
    for (std::size_t j = 0; j < J; ++j)
      if (!in[j] && slack[j] < kAddBelow) {
        in[j] = 1;
        ++added;
      }
    if (added == 0) {
      // rho on its bound 1: eta is not fixed by the objective (a face of optima, see ccp.h). run_ccp
      // takes the face's midpoint over ALL cones from this point; if the face cannot be found from it,
      // solve the full subproblem instead.
      double lo = 0.0, hi = 0.0;
      if (r.x(0) >= 1.0 - 1e-7 && !rho_one_face(full, std::max(r.x(1), std::numeric_limits<double>::min()), lo, hi))
        break;
      r.iterations = iterations;
      r.solve_time_s = time_s;
      return r;
    }
  }
  socp::Result r = socp::solve(full, settings);  // fallback, or the rho = 1 face
  r.iterations += iterations;
  r.solve_time_s += time_s;
  return r;
}

}  // namespace

CcpResult run_ccp(const DesignGrid& g, double alpha, double rho0, double eta0, const Options& options,
                  const SubproblemHook& hook) {
  CcpResult r;
  double rho_prev = rho0, eta_prev = eta0;
  bool have_verified = false;
  for (int it = 1; it <= options.ccp_max_iterations; ++it) {
    const Subproblem sp = build_ccp_subproblem(g, alpha, rho_prev, eta_prev, options);
    if (hook) hook(sp, it);
    const socp::Result sol = options.ccp_constraint_generation
                                 ? solve_by_constraint_generation(sp.problem, Eigen::Vector2d(rho_prev, eta_prev),
                                                                  options.solver)
                                 : socp::solve(sp.problem, options.solver);
    CcpIterate iter;
    iter.status = sol.status;
    iter.solver_iterations = sol.iterations;
    iter.solve_time_s = sol.solve_time_s;
    r.solve_time_s += sol.solve_time_s;
    if (sol.status == socp::Status::PrimalInfeasible && !have_verified) {
      r.iterates.push_back(iter);
      r.outcome = CcpOutcome::Infeasible;
      return r;
    }
    if (sol.status != socp::Status::Solved) {
      r.iterates.push_back(iter);
      r.solver_trouble = true;
      r.note = std::string("SOCP solver returned '") + socp::to_string(sol.status) + "' at CCP iteration " +
               std::to_string(it);
      if (sol.status == socp::Status::PrimalInfeasible)
        r.note += " although the previous iterate is feasible for it (numerical trouble)";
      r.outcome = have_verified ? CcpOutcome::Feasible : CcpOutcome::SolverFailure;
      return r;
    }
    // The solver meets the linear rows of eq. 22 only to its tolerance (rho may come back as
    // 1 + 1e-10, which a twin rightly rejects): project onto 0 <= beta eta <= rho <= 1 exactly. The
    // direct check below runs on the projected values (the move is ~1e-10, the cones' margin 1e-7).
    iter.rho = std::min(sol.x(0), 1.0);
    iter.eta = std::min(std::max(sol.x(1), 0.0), iter.rho / g.beta);
    // On the face rho = 1 every eta of an interval is optimal: take its midpoint (see ccp.h), whichever
    // way the subproblem was solved (the solver's own eta there depends on its path and on the cones
    // present, not on the design).
    if (sol.x(0) >= 1.0 - 1e-7) {
      double lo = 0.0, hi = 0.0;
      // (The solver's eta may sit a rounding error below the bound eta >= 0; start from just inside.)
      if (rho_one_face(sp.problem, std::max(sol.x(1), std::numeric_limits<double>::min()), lo, hi)) {
        iter.rho = 1.0;
        iter.eta = std::min(std::max(0.5 * (lo + hi), 0.0), 1.0 / g.beta);
      }
    }
    const ConstraintCheck chk = check_constraints(g, iter.rho, iter.eta, alpha, 1e-9, options.active_tol);
    iter.verified = chk.holds();
    r.iterates.push_back(iter);
    if (!iter.verified) {
      r.solver_trouble = true;
      r.note = "CCP iteration " + std::to_string(it) + ": solver point fails the direct check (" +
               chk.violation_summary() + ")";
      r.outcome = have_verified ? CcpOutcome::Feasible : CcpOutcome::SolverFailure;
      return r;
    }
    have_verified = true;
    r.rho = iter.rho;
    r.eta = iter.eta;
    r.outcome = CcpOutcome::Feasible;
    const double scale = std::max({iter.rho, iter.eta, 1e-12});
    // Objective (rho) stopped improving (the CCP criterion of Lipp & Boyd); with require_eta_still also eta.
    const bool rho_still = std::abs(iter.rho - rho_prev) <= options.ccp_tol * scale;
    const bool eta_still = std::abs(iter.eta - eta_prev) <= options.ccp_tol * scale;
    const bool still = rho_still && (eta_still || !options.ccp_require_eta_still);
    rho_prev = iter.rho;
    eta_prev = iter.eta;
    if (still) {
      r.converged = true;
      return r;
    }
  }
  r.note = "CCP reached ccp_max_iterations = " + std::to_string(options.ccp_max_iterations) +
           " before rho/eta stopped moving";
  return r;
}

}  // namespace scantwin::designer
