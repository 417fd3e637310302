#include "designer/core/cascade.h"

#include <Eigen/SparseCore>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <stdexcept>

#include "designer/core/peak.h"
#include "designer/socp/solver.h"
#include "twin/format.h"

namespace scantwin::designer {

std::vector<cdouble> cascade_loop(const DesignGrid& g, const Cascade& c) {
  std::vector<cdouble> L(g.size());
  for (std::size_t k = 0; k < g.size(); ++k) L[k] = g.L0[k] * cascade_frf(c, g.w_rad_s[k]);
  return L;
}

double cascade_params_22(const Cascade& c, double beta) {
  double v = -1.0;
  for (const FilterSection& s : c) {
    if (s.kind == FilterSection::Kind::Peak)
      v = std::max({v, beta * s.eta - s.rho, -s.eta, s.rho - 1.0});  // eq. 22
    else
      v = std::max(v, -std::min(s.w_z_rad_s, s.w_p_rad_s));  // a lead/lag needs w_z, w_p > 0 (stable, finite)
    if (!std::isfinite(v)) return INFINITY;
  }
  return v;
}

bool narrow_peak_intervals(const std::vector<double>& freq_hz, const Cascade& c, std::vector<RefinedInterval>& out) {
  out.clear();
  const std::size_t n = freq_hz.size();
  if (n < 2) return true;
  for (const FilterSection& s : c) {
    if (s.kind != FilterSection::Kind::Peak || (s.rho == 0.0 && s.eta == 0.0)) continue;
    if (!(s.eta > 0.0)) return false;
    const double f0 = s.omega_rad_s / (2.0 * M_PI);
    std::size_t k0 = static_cast<std::size_t>(std::lower_bound(freq_hz.begin(), freq_hz.end(), f0) - freq_hz.begin());
    k0 = std::clamp<std::size_t>(k0, 1, n - 1);
    if (s.eta >= kNarrowPeakSpacings * (freq_hz[k0] / freq_hz[k0 - 1] - 1.0)) continue;  // the points resolve it
    const double f_lo = f0 * std::max(0.0, 1.0 - kNarrowPeakSpan * s.eta), f_hi = f0 * (1.0 + kNarrowPeakSpan * s.eta);
    std::size_t k = static_cast<std::size_t>(std::upper_bound(freq_hz.begin(), freq_hz.end(), f_lo) - freq_hz.begin());
    k = k > 0 ? k - 1 : 0;
    for (; k + 1 < n && freq_hz[k] < f_hi; ++k) {
      const double dlog = std::log(freq_hz[k + 1] / freq_hz[k]);
      const double m = std::max(2.0, std::ceil(dlog * kNarrowPeakSubSteps / s.eta));
      if (m > kNarrowPeakMaxSub) return false;
      out.push_back({k, static_cast<int>(m)});
    }
  }
  std::sort(out.begin(), out.end(), [](const RefinedInterval& a, const RefinedInterval& b) {
    return a.k < b.k || (a.k == b.k && a.m > b.m);
  });
  out.erase(std::unique(out.begin(), out.end(), [](const RefinedInterval& a, const RefinedInterval& b) { return a.k == b.k; }),
            out.end());
  return true;
}

ConstraintCheck check_cascade(const DesignGrid& g, const Cascade& c, double alpha, double tol, double active_tol) {
  ConstraintCheck chk = check_loop(g, cascade_loop(g, c), alpha, tol, active_tol);
  chk.params_22 = cascade_params_22(c, g.beta);
  return chk;
}

namespace {

// |z| without hypot's care for overflow and underflow (the search's hot loops; every value here is an
// FRF-scale number far from 1e+-150, and every accepted iterate is checked by check_cascade with std::abs).
inline double mag2(double x, double y) { return std::sqrt(x * x + y * y); }
inline double mag(cdouble z) { return mag2(z.real(), z.imag()); }
// 1 / z without the C99 complex division's handling of infinities (libgcc's __divdc3; z finite, nonzero).
inline cdouble inv(cdouble z) {
  const double n = z.real() * z.real() + z.imag() * z.imag();
  return {z.real() / n, -z.imag() / n};
}

using Clock = std::chrono::steady_clock;

std::string g4(double v) { return format_g(v, 4); }

constexpr int kMaxVars = 3;  // section coefficients per block (a peak's (a, b, c))
// A new section's start and the sweeps: alpha must rise by this (relative) to count.
constexpr double kBlockTol = 1e-4;
constexpr double kSweepTol = 1e-3;
constexpr int kBlockIterations = 6;  // SOCPs per block and sweep
constexpr double kGrowthMax = 1.0;   // g <= 1: at most doubling alpha's linearized room per step
constexpr double kSeedMargin = 1e-6; // a scanned start point meets eqs. 20-21 with this relative margin
// Joint steps (Designer::joint_step): trust region on the scaled coefficients, per sweep.
constexpr double kJointDelta0 = 0.05, kJointDeltaMin = 1e-4, kJointDeltaMax = 0.5;
constexpr int kJointSteps = 8;
constexpr double kEtaGridSpacings = 0.5;  // eta_floor (data resolution)
constexpr double kMaxWindingStep = 170.0 * M_PI / 180.0;  // siso_winding_unchanged, between FRF points
// Between-point evaluation (narrow_peak_intervals, cascade.h) where the loop without filter is smooth
// (arg L0, arg (1 + L0) step by at most kSmoothPhase, log |L0| by kSmoothLog between the two FRF
// points); each step of arg r there at most kMaxRefinedStep.
constexpr double kResolvedSpacings = kNarrowPeakSpacings;
constexpr double kSmoothPhase = M_PI / 8.0, kSmoothLog = 0.2;
constexpr double kMaxRefinedStep = M_PI / 4.0;

// One section's coefficients as affine functions at every FRF point: N_k(x) = n0_k + sum_i x_i nx_k[i],
// D_k(x) likewise; x is scaled to O(1) (peak: a / w_c^2, b / w_c, c / w_c with w_c the line; lead:
// w_ref / w_z, w_ref / w_p).
struct Block {
  FilterSection::Kind kind = FilterSection::Kind::Peak;
  int nv = 0;
  bool tuned = false;           // peak: omega free in its band (x = (x0, x1, x2)); else x = (x1, x2), x0 fixed
  double w_scale = 1.0;         // w_c (peak) or w_ref (lead), rad/s
  double x0_fixed = 1.0;        // peak, omega fixed: (omega / w_c)^2
  std::array<double, kMaxVars> x{};
  std::vector<cdouble> n0, d0;
  std::vector<std::array<cdouble, kMaxVars>> nx, dx;
  struct Row {
    std::array<double, kMaxVars> a{};
    double h = 0.0;
  };
  std::vector<Row> rows;        // a . x <= h (eq. 22, bands)
  bool rho_cone = false;        // tuned peak: ||(x1, x0 - 1)|| <= x0 + 1 (rho <= 1)
  // Bounds used by the projection back onto the section's admissible set.
  double x0_lo = 1.0, x0_hi = 1.0, u_lo = 0.0, u_hi = 0.0, ratio_max = 1.0, beta = 2.0;
  double eta_guard = 0.0;       // peak: every iterate keeps eta >= this (see eta_floor)
};

// A peak's damping floor (data resolution): its poles' half-power half-width eta omega spans at least
// kEtaGridSpacings FRF intervals at omega, so that the filter's half-power band always holds an FRF
// point where eq. 19 sees it (a sharper filter between two points is judged only where it is not).
// Stability between the points is not what this floor is for: a peak narrower than kResolvedSpacings
// intervals is evaluated between the FRF points (refined_intervals, siso_winding_unchanged), its
// response exactly and the loop without filter interpolated where it is smooth, and refused where the
// loop is not. A section that starts below the floor (the paper's design may: rho = 1, eta ~ 1e-5 on
// the twin's default scenario), or grows from the identity (rho = eta = 0: no floor, it would cost
// alpha before the section could pay), is kept from going lower than it is.
double eta_resolved(const DesignGrid& g, double omega_rad_s, double spacings = kEtaGridSpacings) {
  const auto it = std::lower_bound(g.freq_hz.begin(), g.freq_hz.end(), omega_rad_s / (2.0 * M_PI));
  std::size_t k = static_cast<std::size_t>(it - g.freq_hz.begin());
  k = std::clamp<std::size_t>(k, 1, g.size() - 1);
  return spacings * (g.freq_hz[k] / g.freq_hz[k - 1] - 1.0);
}
double eta_floor(const DesignGrid& g, const FilterSection& s) {
  const double eta_min = eta_resolved(g, s.line_omega_rad_s > 0.0 ? s.line_omega_rad_s : s.omega_rad_s);
  return s.eta > 0.0 ? std::min(eta_min, s.eta) : 0.0;
}

Block make_block(const DesignGrid& g, const FilterSection& s, const Options& o, double w_ref) {
  Block b;
  b.kind = s.kind;
  b.beta = g.beta;
  const std::size_t n = g.size();
  b.n0.resize(n);
  b.d0.resize(n);
  b.nx.assign(n, {});
  b.dx.assign(n, {});
  auto row = [&](std::array<double, kMaxVars> a, double h) { b.rows.push_back({a, h}); };
  if (s.kind == FilterSection::Kind::Peak) {
    const double wc = s.line_omega_rad_s > 0.0 ? s.line_omega_rad_s : s.omega_rad_s;
    b.w_scale = wc;
    b.tuned = o.cascade.tune_omega;
    const double r = s.omega_rad_s / wc;
    const double x0 = r * r, x1 = 2.0 * s.rho * r, x2 = 2.0 * s.eta * r;
    const double B = o.cascade.omega_band;
    const double eta_f = eta_floor(g, s);
    b.x0_lo = (1.0 - B) * (1.0 - B);
    b.x0_hi = (1.0 + B) * (1.0 + B);
    for (std::size_t k = 0; k < n; ++k) {
      const double W = g.w_rad_s[k] / wc, W2 = W * W;
      if (b.tuned) {
        b.n0[k] = b.d0[k] = cdouble(-W2, 0.0);
        b.nx[k] = {cdouble(1.0, 0.0), cdouble(0.0, W), cdouble(0.0, 0.0)};
        b.dx[k] = {cdouble(1.0, 0.0), cdouble(0.0, 0.0), cdouble(0.0, W)};
      } else {
        b.n0[k] = b.d0[k] = cdouble(x0 - W2, 0.0);
        b.nx[k] = {cdouble(0.0, W), cdouble(0.0, 0.0), cdouble(0.0, 0.0)};
        b.dx[k] = {cdouble(0.0, 0.0), cdouble(0.0, W), cdouble(0.0, 0.0)};
      }
    }
    if (b.tuned) {
      b.nv = 3;
      b.x = {x0, x1, x2};
      // eta >= eta_f, i.e. x2 >= 2 eta_f sqrt(x0): sqrt is concave, so its tangent at the current x0
      // bounds it from above and x2 >= 2 eta_f (sqrt(x0c) + (x0 - x0c) / (2 sqrt(x0c))) is a linear
      // sufficient condition, exact at the current point.
      const double sq = std::sqrt(x0);
      row({eta_f / sq, 0.0, -1.0}, -eta_f * sq);
      b.eta_guard = eta_f;
      row({0.0, -1.0, g.beta}, 0.0);    // beta eta <= rho
      row({1.0, 0.0, 0.0}, b.x0_hi);    // omega <= (1 + band) line
      row({-1.0, 0.0, 0.0}, -b.x0_lo);  // omega >= (1 - band) line
      b.rho_cone = true;                // rho <= 1
    } else {
      b.nv = 2;
      b.x0_fixed = x0;
      b.x = {x1, x2, 0.0};
      row({0.0, -1.0, 0.0}, -2.0 * eta_f * r);  // eta >= eta_f
      b.eta_guard = eta_f;
      row({-1.0, g.beta, 0.0}, 0.0);            // beta eta <= rho
      row({1.0, 0.0, 0.0}, 2.0 * std::sqrt(x0));  // rho <= 1
    }
  } else {
    b.w_scale = w_ref;
    b.nv = 2;
    b.x = {w_ref / s.w_z_rad_s, w_ref / s.w_p_rad_s, 0.0};
    for (std::size_t k = 0; k < n; ++k) {
      const double W = g.w_rad_s[k] / w_ref;
      b.n0[k] = b.d0[k] = cdouble(1.0, 0.0);
      b.nx[k] = {cdouble(0.0, W), cdouble(0.0, 0.0), cdouble(0.0, 0.0)};
      b.dx[k] = {cdouble(0.0, 0.0), cdouble(0.0, W), cdouble(0.0, 0.0)};
    }
    b.u_lo = 1.0 / o.cascade.compensator_band[1];
    b.u_hi = 1.0 / o.cascade.compensator_band[0];
    b.ratio_max = o.cascade.compensator_max_ratio;
    for (int i = 0; i < 2; ++i) {
      std::array<double, kMaxVars> a{};
      a[i] = 1.0;
      row(a, b.u_hi);
      a[i] = -1.0;
      row(a, -b.u_lo);
    }
    row({1.0, -b.ratio_max, 0.0}, 0.0);  // w_p / w_z <= max_ratio
    row({-b.ratio_max, 1.0, 0.0}, 0.0);  // w_z / w_p <= max_ratio
  }
  return b;
}

// The section of block coefficients x, projected onto its admissible set (the solver meets the linear
// rows only to its tolerance; the move is ~1e-9, far inside the cones' margin).
FilterSection section_of(const Block& b, const std::array<double, kMaxVars>& x, const FilterSection& like) {
  FilterSection s = like;
  if (b.kind == FilterSection::Kind::Peak) {
    const double x0 = b.tuned ? std::clamp(x[0], b.x0_lo, b.x0_hi) : b.x0_fixed;
    const double x1 = b.tuned ? x[1] : x[0], x2 = b.tuned ? x[2] : x[1];
    const double r = std::sqrt(x0);
    s.omega_rad_s = b.w_scale * r;
    s.rho = std::clamp(x1 / (2.0 * r), 0.0, 1.0);
    s.eta = std::clamp(x2 / (2.0 * r), std::min(b.eta_guard, s.rho / b.beta), s.rho / b.beta);
  } else {
    double u = std::clamp(x[0], b.u_lo, b.u_hi), v = std::clamp(x[1], b.u_lo, b.u_hi);
    u = std::clamp(u, v / b.ratio_max, v * b.ratio_max);
    s.w_z_rad_s = b.w_scale / u;
    s.w_p_rad_s = b.w_scale / v;
  }
  return s;
}

// A peak section meets its block's damping floor, or is the identity (rho = eta = 0, F = 1).
bool keeps_floor(const Block& b, const FilterSection& s) {
  if (s.kind != FilterSection::Kind::Peak) return true;
  return (s.rho == 0.0 && s.eta == 0.0) || s.eta >= b.eta_guard * (1.0 - 1e-9);
}

// One 3-dim cone s = h - G z in Q^3 over z = (x, g), data scaled to O(1).
struct Cone {
  std::array<double, 3> h{};
  std::array<std::array<double, kMaxVars + 1>, 3> G{};
  double slack(const std::array<double, kMaxVars + 1>& z, int n) const {
    std::array<double, 3> s{};
    for (int r = 0; r < 3; ++r) {
      s[r] = h[r];
      for (int i = 0; i < n; ++i) s[r] -= G[r][i] * z[i];
    }
    return s[0] - mag2(s[1], s[2]);
  }
};

// The linearized subproblem of one block at alpha (see cascade.h): cones of eqs. 26-28 at every point.
struct BlockProblem {
  int n = 0;  // variables: the block's nv, then g
  std::vector<Block::Row> rows;  // on x (g's bounds are added when assembling)
  std::vector<Cone> cones;
  bool has_rho_cone = false;
};

// Re(q E(x)) for E(x) = e0 + sum x_i e_i: (constant, coefficients).
void real_part_along(cdouble q, cdouble e0, const std::array<cdouble, kMaxVars>& e, int nv, double& c0,
                     std::array<double, kMaxVars + 1>& c) {
  c0 = (q * e0).real();
  for (int i = 0; i < nv; ++i) c[static_cast<std::size_t>(i)] = (q * e[static_cast<std::size_t>(i)]).real();
}

BlockProblem build_block_problem(const DesignGrid& g, const Block& b, const std::vector<cdouble>& L_other,
                                 double alpha, const Options& o) {
  BlockProblem p;
  const int nv = b.nv;
  p.n = nv + 1;
  p.rows = b.rows;
  p.has_rho_cone = b.rho_cone;
  const double m1 = 1.0 + o.constraint_margin;
  const std::size_t N = g.size();
  p.cones.reserve(3 * N);
  for (std::size_t k = 0; k < N; ++k) {
    const cdouble Lo = L_other[k];
    cdouble Np = b.n0[k], Dp = b.d0[k];
    for (int i = 0; i < nv; ++i) {
      Np += b.x[static_cast<std::size_t>(i)] * b.nx[k][static_cast<std::size_t>(i)];
      Dp += b.x[static_cast<std::size_t>(i)] * b.dx[k][static_cast<std::size_t>(i)];
    }
    // v19 = L_o N + D and v20 = L_o N + sigma D, affine in x.
    std::array<cdouble, kMaxVars> v19x{}, v20x{};
    for (int i = 0; i < nv; ++i) {
      const std::size_t j = static_cast<std::size_t>(i);
      v19x[j] = Lo * b.nx[k][j] + b.dx[k][j];
      v20x[j] = Lo * b.nx[k][j] + g.sigma * b.dx[k][j];
    }
    const cdouble v19_0 = Lo * b.n0[k] + b.d0[k], v20_0 = Lo * b.n0[k] + g.sigma * b.d0[k];
    const cdouble u19 = Lo * Np + Dp, u20 = Lo * Np + g.sigma * Dp;
    if (!(mag(u19) > 0.0) || !(mag(u20) > 0.0) || !std::isfinite(mag(u19)) ||
        !std::isfinite(mag(u20)))
      throw std::logic_error("cascade CCP: linearization point gives |v| = 0 (cannot linearize eqs. 26-28)");
    const cdouble q19 = std::conj(u19) / mag(u19), q20 = std::conj(u20) / mag(u20);
    // A cone: weight * ||E(x)|| <= Re(q v(x)) - gcoef g, E = D (eqs. 26, 27) or N (eq. 28).
    auto add = [&](cdouble q, cdouble v0, const std::array<cdouble, kMaxVars>& vx, double weight, bool of_N,
                   double gcoef) {
      Cone c;
      double t0 = 0.0;
      std::array<double, kMaxVars + 1> t{};
      real_part_along(q, v0, vx, nv, t0, t);
      t[static_cast<std::size_t>(nv)] = -gcoef;
      const cdouble e0 = of_N ? b.n0[k] : b.d0[k];
      const auto& ex = of_N ? b.nx[k] : b.dx[k];
      // s0 = t0 + t . z, s1 = w Re E(x), s2 = w Im E(x); s = h - G z.
      c.h = {t0, weight * e0.real(), weight * e0.imag()};
      for (int i = 0; i <= nv; ++i) c.G[0][static_cast<std::size_t>(i)] = -t[static_cast<std::size_t>(i)];
      for (int i = 0; i < nv; ++i) {
        c.G[1][static_cast<std::size_t>(i)] = -weight * ex[static_cast<std::size_t>(i)].real();
        c.G[2][static_cast<std::size_t>(i)] = -weight * ex[static_cast<std::size_t>(i)].imag();
      }
      double big = 0.0;
      for (int r = 0; r < 3; ++r) {
        big = std::max(big, std::abs(c.h[static_cast<std::size_t>(r)]));
        for (int i = 0; i <= nv; ++i) big = std::max(big, std::abs(c.G[static_cast<std::size_t>(r)][static_cast<std::size_t>(i)]));
      }
      const double sc = big > 0.0 ? 1.0 / big : 1.0;  // one positive factor per cone keeps it a cone
      for (int r = 0; r < 3; ++r) {
        c.h[static_cast<std::size_t>(r)] *= sc;
        for (int i = 0; i <= nv; ++i) c.G[static_cast<std::size_t>(r)][static_cast<std::size_t>(i)] *= sc;
      }
      p.cones.push_back(c);
    };
    const double W = alpha * g.d[k];  // eq. 12
    if (W > 0.0) add(q19, v19_0, v19x, m1 * W, false, W * mag(Dp));  // eq. 26, tightened by g
    add(q20, v20_0, v20x, m1 * g.r_m, false, 0.0);                          // eq. 27
    if (g.lambda[k] > 0.0) add(q19, v19_0, v19x, m1 * g.lambda[k] * mag(Lo), true, 0.0);  // eq. 28
  }
  return p;
}

// The SOCP of a block problem on the cones `keep`: maximize g; rows; g in [-1, kGrowthMax].
socp::Problem assemble(const BlockProblem& bp, const std::vector<std::size_t>& keep) {
  const int n = bp.n, nv = n - 1;
  const int n_lin = static_cast<int>(bp.rows.size()) + 2;
  const int n_soc = static_cast<int>(keep.size()) + (bp.has_rho_cone ? 1 : 0);
  const int m = n_lin + 3 * n_soc;
  socp::Problem p;
  p.c = Eigen::VectorXd::Zero(n);
  p.c(nv) = -1.0;  // minimize -g
  p.A.resize(0, n);
  p.b.resize(0);
  p.h = Eigen::VectorXd::Zero(m);
  p.num_nonneg = n_lin;
  p.soc_dims.assign(static_cast<std::size_t>(n_soc), 3);
  std::vector<Eigen::Triplet<double>> t;
  int r = 0;
  for (const Block::Row& row : bp.rows) {
    for (int i = 0; i < nv; ++i)
      if (row.a[static_cast<std::size_t>(i)] != 0.0) t.emplace_back(r, i, row.a[static_cast<std::size_t>(i)]);
    p.h(r++) = row.h;
  }
  t.emplace_back(r, nv, 1.0);  // g <= kGrowthMax
  p.h(r++) = kGrowthMax;
  t.emplace_back(r, nv, -1.0);  // g >= -1
  p.h(r++) = 1.0;
  if (bp.has_rho_cone) {  // (1 + x0, x1, x0 - 1) in Q^3: rho <= 1 (tuned peak, x = (x0, x1, x2))
    p.h(r) = 1.0;
    t.emplace_back(r, 0, -1.0);
    p.h(r + 1) = 0.0;
    t.emplace_back(r + 1, 1, -1.0);
    p.h(r + 2) = -1.0;
    t.emplace_back(r + 2, 0, -1.0);
    r += 3;
  }
  for (std::size_t j : keep) {
    const Cone& c = bp.cones[j];
    for (int q = 0; q < 3; ++q) {
      p.h(r + q) = c.h[static_cast<std::size_t>(q)];
      for (int i = 0; i < n; ++i) {
        const double v = c.G[static_cast<std::size_t>(q)][static_cast<std::size_t>(i)];
        if (v != 0.0) t.emplace_back(r + q, i, v);
      }
    }
    r += 3;
  }
  p.G.resize(m, n);
  p.G.setFromTriplets(t.begin(), t.end());
  return p;
}

// Constraint generation (as ccp.h): a working set of the least-slack cones at z_prev, grown by every
// cone the solution violates or nearly touches; a relaxation, so a solution meeting all cones is
// optimal for the full subproblem, and infeasibility of the reduced one proves the full one
// infeasible. Other outcomes fall back to the full subproblem.
socp::Result solve_block(const BlockProblem& bp, const std::array<double, kMaxVars + 1>& z_prev,
                         const socp::Settings& settings, int& socps) {
  constexpr double kAddBelow = 1e-7;
  const std::size_t J = bp.cones.size();
  const std::size_t start = std::min<std::size_t>(J, 48);
  std::vector<std::size_t> all(J);
  for (std::size_t j = 0; j < J; ++j) all[j] = j;
  if (J <= 2 * start) {
    ++socps;
    return socp::solve(assemble(bp, all), settings);
  }
  std::vector<double> slack(J);
  for (std::size_t j = 0; j < J; ++j) slack[j] = bp.cones[j].slack(z_prev, bp.n);
  std::vector<std::size_t> order = all;
  std::nth_element(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(start), order.end(),
                   [&](std::size_t a, std::size_t b) { return slack[a] < slack[b]; });
  std::vector<char> in(J, 0);
  for (std::size_t i = 0; i < start; ++i) in[order[i]] = 1;
  for (int round = 0; round < 20; ++round) {
    std::vector<std::size_t> keep;
    for (std::size_t j = 0; j < J; ++j)
      if (in[j]) keep.push_back(j);
    ++socps;
    socp::Result r = socp::solve(assemble(bp, keep), settings);
    if (r.status == socp::Status::PrimalInfeasible) return r;
    if (r.status != socp::Status::Solved) break;
    std::array<double, kMaxVars + 1> z{};
    for (int i = 0; i < bp.n; ++i) z[static_cast<std::size_t>(i)] = r.x(i);
    std::size_t added = 0;
    for (std::size_t j = 0; j < J; ++j)
      if (!in[j] && bp.cones[j].slack(z, bp.n) < kAddBelow) {
        in[j] = 1;
        ++added;
      }
    if (added == 0) return r;
  }
  ++socps;
  return socp::solve(assemble(bp, all), settings);
}

// The cascade's state during the design.
struct State {
  Cascade c;
  std::vector<cdouble> L;  // its loop
  double alpha = 0.0;      // eq. 19's closed-form bound
};

// Eqs. 20-21 hold at every point with relative margin `margin` (eq. 19 is what alpha_limit_of measures).
bool stability_families_hold(const DesignGrid& g, const std::vector<cdouble>& L, double margin) {
  const double m1 = 1.0 + margin;
  for (std::size_t k = 0; k < g.size(); ++k) {
    if (mag(L[k] + g.sigma) < m1 * g.r_m) return false;                                  // eq. 20
    if (g.lambda[k] > 0.0 && m1 * g.lambda[k] * mag(L[k]) > mag(1.0 + L[k])) return false;  // eq. 21
  }
  return true;
}

// The intervals narrow_peak_intervals names, where the loop without filter is smooth (the FRF is
// measured data: it is interpolated only where neighbouring points say it is smooth, as the twin's own
// check does, twin/nyquist.h); false where a narrow peak needs an interval where it is not.
using Refined = RefinedInterval;
bool refined_intervals(const DesignGrid& g, const Cascade& c, std::vector<Refined>& out) {
  if (!narrow_peak_intervals(g.freq_hz, c, out)) return false;
  for (const Refined& r : out) {
    const cdouble a = g.L0[r.k], b = g.L0[r.k + 1];
    if (!(std::abs(std::arg(b / a)) <= kSmoothPhase) || !(std::abs(std::arg((1.0 + b) / (1.0 + a))) <= kSmoothPhase) ||
        !(std::abs(std::log(std::abs(b) / std::abs(a))) <= kSmoothLog))
      return false;
  }
  return true;
}

// Between FRF points k and k + 1 at t in (0, 1): w, and L0 interpolated in log-magnitude and phase,
// linearly in log f (exact for power laws; the identification's own interpolation), lambda linearly
// (where eq. 21 applies at only one end, the larger value: the band never shrinks).
struct BetweenPoint {
  double w;
  cdouble L0;
  double lambda;
};
BetweenPoint between(const DesignGrid& g, std::size_t k, double t) {
  BetweenPoint p;
  p.w = g.w_rad_s[k] * std::pow(g.w_rad_s[k + 1] / g.w_rad_s[k], t);
  const cdouble a = g.L0[k], b = g.L0[k + 1];
  p.L0 = std::polar(std::abs(a) * std::pow(std::abs(b) / std::abs(a), t), std::arg(a) + t * std::arg(b / a));
  const double la = g.lambda[k], lb = g.lambda[k + 1];
  p.lambda = la > 0.0 && lb > 0.0 ? la + t * (lb - la) : std::max(la, lb);
  return p;
}

// The axis' own Nyquist count is that of the loop without filter (eqs. 19-22 on the grid do not
// ensure it: a loop with a large gain near crossover can circle -1 and the circle of eq. 20 without
// touching them): the winding of r = (1 + L) / (1 + L0) over the grid is 0, closed below the grid by
// the filter's closed form (|L0| >> 1 there, r ~ F) and above it by the segment to 1 (as mimo.h);
// every phase step below kMaxWindingStep (170 degrees: the principal value is unambiguous; the paper's
// own design can be narrower than the grid, rho = 1 and eta ~ 1e-5 on the twin's default scenario).
// Where a peak is narrower than the grid resolves (refined_intervals), r is evaluated between the FRF
// points too (the filters exactly, L0 interpolated), every step there below kMaxRefinedStep, and eqs.
// 20-21 must hold at those points as at the FRF points (with relative margin `margin`).
// False where that cannot be shown.
bool siso_winding_unchanged(const DesignGrid& g, const Cascade& c, const std::vector<cdouble>& L,
                            double margin = 0.0) {
  const std::size_t n = g.size();
  std::vector<Refined> refined;
  if (!refined_intervals(g, c, refined)) return false;
  const double m1 = 1.0 + margin;
  std::size_t next_refined = 0;
  double phase = 0.0;
  cdouble prev;
  for (std::size_t k = 0; k < n; ++k) {
    const bool refined_here = k > 0 && next_refined < refined.size() && refined[next_refined].k == k - 1;
    if (refined_here) {
      const int m = refined[next_refined++].m;
      for (int i = 1; i < m; ++i) {
        const BetweenPoint p = between(g, k - 1, static_cast<double>(i) / m);
        const cdouble Lp = p.L0 * cascade_frf(c, p.w);
        if (mag(Lp + g.sigma) < m1 * g.r_m) return false;                                  // eq. 20
        if (p.lambda > 0.0 && m1 * p.lambda * mag(Lp) > mag(1.0 + Lp)) return false;       // eq. 21
        const cdouble r = (1.0 + Lp) / (1.0 + p.L0);
        if (!(std::abs(r) > 0.0) || !std::isfinite(r.real()) || !std::isfinite(r.imag())) return false;
        const double step = std::arg(r / prev);
        if (std::abs(step) >= kMaxRefinedStep) return false;
        phase += step;
        prev = r;
      }
    }
    const cdouble r = (1.0 + L[k]) / (1.0 + g.L0[k]);
    if (!(std::abs(r) > 0.0) || !std::isfinite(r.real()) || !std::isfinite(r.imag())) return false;
    if (k == 0) {
      cdouble prev_f(1.0, 0.0);
      double low = 0.0;
      for (int i = 0; i <= 200; ++i) {
        const cdouble f = cascade_frf(c, g.w_rad_s[0] * std::pow(10.0, -6.0 + 6.0 * i / 200.0));
        low += std::arg(f / prev_f);
        prev_f = f;
      }
      if (std::abs(r / prev_f - 1.0) < 0.5) phase = low + std::arg(r / prev_f);
      else if (std::abs(r - 1.0) < 1.0) phase = std::arg(r);
      else return false;
    } else {
      const double step = std::arg(r / prev);
      if (std::abs(step) >= (refined_here ? kMaxRefinedStep : kMaxWindingStep)) return false;  // a turn could hide in it
      phase += step;
    }
    prev = r;
  }
  if (!(std::abs(prev - 1.0) < 1.0)) return false;
  phase -= std::arg(prev);
  return std::abs(phase) < M_PI;  // 0 turns (a turn is 2 pi)
}

struct Designer {
  const DesignGrid& g;
  const Options& o;
  double w_ref = 1.0;
  CascadeSummary& out;
  // The subproblems only propose steps (each is line-searched and checked directly on the true cascade),
  // so they are solved to 1e-6 instead of the paper's CCP's 1e-8: fewer interior-point iterations.
  socp::Settings proposal_settings = [this] {
    socp::Settings st = o.solver;
    st.feastol = std::max(st.feastol, 1e-6);
    st.abstol = std::max(st.abstol, 1e-6);
    st.reltol = std::max(st.reltol, 1e-6);
    st.feastol_inacc = std::max(st.feastol_inacc, st.feastol);
    st.abstol_inacc = std::max(st.abstol_inacc, st.abstol);
    st.reltol_inacc = std::max(st.reltol_inacc, st.reltol);
    // No iterative refinement of the Newton directions: it roughly doubles the cost of each of these
    // small SOCPs (12 variables, ~200 rows), and the solver's stop still tests the residuals of the
    // problem itself at 1e-6; on bench_cascade's cases the iterates are the same (bench/RESULTS.md).
    st.refinement_steps = 0;
    return st;
  }();

  State make_state(Cascade c) const {
    State s;
    s.c = std::move(c);
    s.L = cascade_loop(g, s.c);
    s.alpha = alpha_limit_of(g, s.L);
    return s;
  }

  // Loop of the cascade without section j.
  std::vector<cdouble> loop_without(const State& s, std::size_t j) const {
    std::vector<cdouble> L(g.size());
    for (std::size_t k = 0; k < g.size(); ++k) L[k] = s.L[k] * inv(section_frf(s.c[j], g.w_rad_s[k]));
    return L;
  }

  // Up to kBlockIterations CCP steps on section j; true if alpha rose.
  bool improve_block(State& s, std::size_t j) {
    const double alpha_start = s.alpha;
    for (int it = 0; it < kBlockIterations; ++it) {
      const Block b = make_block(g, s.c[j], o, w_ref);
      const std::vector<cdouble> L_other = loop_without(s, j);
      // At alpha_i slightly below the current bound, x_prev meets the tightened eq. 19 cones strictly.
      const double alpha_i = s.alpha / (1.0 + 2.0 * o.constraint_margin + 1e-9);
      const BlockProblem bp = build_block_problem(g, b, L_other, alpha_i, o);
      std::array<double, kMaxVars + 1> z_prev{};
      for (int i = 0; i < b.nv; ++i) z_prev[static_cast<std::size_t>(i)] = b.x[static_cast<std::size_t>(i)];
      const socp::Result r = solve_block(bp, z_prev, proposal_settings, out.socps);
      if (r.status != socp::Status::Solved) {
        if (r.status != socp::Status::PrimalInfeasible) {
          ++out.solver_failures;
          out.notes.push_back("section " + std::to_string(j + 1) + ": SOCP solver returned '" +
                              socp::to_string(r.status) + "'; the section stays where it was");
        }
        break;
      }
      // Line search on the segment x_prev -> x (all of it meets eqs. 19-21 at alpha_i).
      State best = s;
      for (const double t : {1.0, 0.5, 0.25}) {
        std::array<double, kMaxVars> x{};
        for (int i = 0; i < b.nv; ++i) {
          const std::size_t q = static_cast<std::size_t>(i);
          x[q] = b.x[q] + t * (r.x(i) - b.x[q]);
        }
        Cascade c = s.c;
        c[j] = section_of(b, x, s.c[j]);
        State cand = make_state(std::move(c));
        if (std::isfinite(cand.alpha) && cand.alpha > best.alpha && stability_families_hold(g, cand.L, 0.0) &&
            cascade_params_22(cand.c, g.beta) <= 0.0 && keeps_floor(b, cand.c[j]) &&
            siso_winding_unchanged(g, cand.c, cand.L))
          best = std::move(cand);
      }
      if (!(best.alpha > s.alpha * (1.0 + 1e-12))) break;
      const double before = s.alpha;
      accept(s, std::move(best));
      if (s.alpha < before * (1.0 + kBlockTol)) break;  // this section has stopped moving alpha
    }
    return s.alpha > alpha_start * (1.0 + kBlockTol);
  }

  // Every accepted iterate is checked directly on eqs. 19-22 of the whole cascade.
  void accept(State& s, State next) {
    const double alpha = next.alpha * (1.0 - 1e-12);
    const ConstraintCheck chk = check_cascade(g, next.c, alpha, 1e-9, o.active_tol);
    if (!chk.holds())
      throw std::logic_error("cascade design: accepted iterate fails the direct check of eqs. 19-22: " +
                             chk.violation_summary());
    if (!siso_winding_unchanged(g, next.c, next.L))
      throw std::logic_error("cascade design: accepted iterate changes the axis' Nyquist count");
    ++out.accepted;
    s = std::move(next);
  }

  // Sweeps over all sections until alpha rises by less than kSweepTol per sweep.
  void sweep(State& s) {
    double delta = kJointDelta0;
    for (int i = 0; i < o.cascade.max_sweeps; ++i) {
      const double a0 = s.alpha;
      ++out.sweeps;
      for (std::size_t j = 0; j < s.c.size(); ++j) improve_block(s, j);
      if (s.c.size() > 1)
        for (int js = 0; js < kJointSteps && delta >= kJointDeltaMin; ++js) {
          const double before = s.alpha;
          ++out.joint_steps;
          const JointStep step = joint_step(s, delta);
          if (step == JointStep::Stationary) {
            ++out.joint_stationary;
            // A smaller trust region is a subset of this one (same rows, tighter box): it cannot find
            // g > 0 either. The remaining steps of the sweep would fail one by one; only their shrinking
            // of delta is kept (the next sweep starts where it would have).
            for (++js; js < kJointSteps && delta >= kJointDeltaMin; ++js) delta /= 4.0;
          } else if (step == JointStep::Taken && o.cascade.joint_min_gain > 0.0 &&
                     s.alpha < before * (1.0 + o.cascade.joint_min_gain)) {
            // The joint steps have stopped moving alpha (as a section's block steps do at kBlockTol):
            // the next sweep's block steps, or its stop, take it from here (delta as it was left).
            ++out.joint_small;
            break;
          }
        }
      // Stop at the bisection's resolution (alpha_stop_ratio): what the paper's design resolves alpha to.
      if (!(s.alpha > a0 * std::min(o.alpha_stop_ratio, 1.0 + kSweepTol * 10.0))) break;
    }
  }

  // One joint step over all sections (see cascade.h): the loop linearized in every section's
  // coefficients, L(x + dx) ~ L + J dx with dL / dx_i = L (dN/dx_i / N - dD/dx_i / D); eqs. 19 and 20
  // as linear rows in the linearized loop (eq. 19 with the growth g), eq. 21 as a cone, the sections'
  // own rows and a box |dx_i| <= delta (trust region). The step is a proposal only: it is taken where
  // the true cascade (line search t = 1, 1/2, 1/4) raises alpha with eqs. 20-22 holding; delta
  // doubles after a full step and shrinks 4x when none is taken.
  enum class JointStep { Taken, Failed, Stationary };
  JointStep joint_step(State& s, double& delta) {
    std::vector<Block> blocks;
    std::vector<int> offset;
    int nx = 0;
    for (const FilterSection& sec : s.c) {
      blocks.push_back(make_block(g, sec, o, w_ref));
      offset.push_back(nx);
      nx += blocks.back().nv;
    }
    const int n = nx + 1;  // (dx, g)
    const std::size_t N = g.size();
    const double alpha_i = s.alpha / (1.0 + 2.0 * o.constraint_margin + 1e-9);
    const double m1 = 1.0 + o.constraint_margin;
    // Rows a . z <= h (dense, n wide) and 3-dim cones (h - G z in Q^3).
    struct Row { std::vector<double> a; double h; };
    std::vector<Row> fixed_rows, point_rows;
    struct JCone { std::array<double, 3> h; std::array<std::vector<double>, 3> G; };
    std::vector<JCone> cones;
    for (std::size_t bi = 0; bi < blocks.size(); ++bi) {
      const Block& b = blocks[bi];
      for (const Block::Row& r : b.rows) {
        Row row{std::vector<double>(static_cast<std::size_t>(n), 0.0), r.h};
        for (int i = 0; i < b.nv; ++i) {
          row.a[static_cast<std::size_t>(offset[bi] + i)] = r.a[static_cast<std::size_t>(i)];
          row.h -= r.a[static_cast<std::size_t>(i)] * b.x[static_cast<std::size_t>(i)];
        }
        fixed_rows.push_back(row);
      }
      for (int i = 0; i < b.nv; ++i)
        for (double sign : {1.0, -1.0}) {
          Row row{std::vector<double>(static_cast<std::size_t>(n), 0.0), delta};
          row.a[static_cast<std::size_t>(offset[bi] + i)] = sign;
          fixed_rows.push_back(row);
        }
      if (b.rho_cone) {  // (1 + x0 + dx0, x1 + dx1, x0 + dx0 - 1) in Q^3
        JCone c;
        for (auto& r : c.G) r.assign(static_cast<std::size_t>(n), 0.0);
        c.h = {1.0 + b.x[0], b.x[1], b.x[0] - 1.0};
        c.G[0][static_cast<std::size_t>(offset[bi])] = -1.0;
        c.G[1][static_cast<std::size_t>(offset[bi] + 1)] = -1.0;
        c.G[2][static_cast<std::size_t>(offset[bi])] = -1.0;
        cones.push_back(c);
      }
    }
    {
      Row up{std::vector<double>(static_cast<std::size_t>(n), 0.0), kGrowthMax};
      up.a[static_cast<std::size_t>(nx)] = 1.0;
      fixed_rows.push_back(up);
      Row lo{std::vector<double>(static_cast<std::size_t>(n), 0.0), 1.0};
      lo.a[static_cast<std::size_t>(nx)] = -1.0;
      fixed_rows.push_back(lo);
    }
    std::vector<cdouble> J(static_cast<std::size_t>(nx));
    for (std::size_t k = 0; k < N; ++k) {
      const cdouble L = s.L[k];
      for (std::size_t bi = 0; bi < blocks.size(); ++bi) {
        const Block& b = blocks[bi];
        cdouble Nv = b.n0[k], Dv = b.d0[k];
        for (int i = 0; i < b.nv; ++i) {
          Nv += b.x[static_cast<std::size_t>(i)] * b.nx[k][static_cast<std::size_t>(i)];
          Dv += b.x[static_cast<std::size_t>(i)] * b.dx[k][static_cast<std::size_t>(i)];
        }
        const cdouble LN = L * inv(Nv), LD = L * inv(Dv);  // dL / dx_i = L (dN/dx_i / N - dD/dx_i / D)
        for (int i = 0; i < b.nv; ++i)
          J[static_cast<std::size_t>(offset[bi] + i)] =
              LN * b.nx[k][static_cast<std::size_t>(i)] - LD * b.dx[k][static_cast<std::size_t>(i)];
      }
      const cdouble one_plus = 1.0 + L, plus_sigma = L + g.sigma;
      const cdouble q19 = std::conj(one_plus) / mag(one_plus), q20 = std::conj(plus_sigma) / mag(plus_sigma);
      const double W = alpha_i * g.d[k];
      if (W > 0.0) {  // alpha_i |d| (1 + g) <= Re(q19 (1 + L + J dx)), scaled by 1 / (alpha_i |d|)
        Row r{std::vector<double>(static_cast<std::size_t>(n), 0.0), mag(one_plus) / (m1 * W) - 1.0};
        for (int i = 0; i < nx; ++i) r.a[static_cast<std::size_t>(i)] = -(q19 * J[static_cast<std::size_t>(i)]).real() / (m1 * W);
        r.a[static_cast<std::size_t>(nx)] = 1.0;
        point_rows.push_back(r);
      }
      {  // m1 r_m <= Re(q20 (L + sigma + J dx)), scaled by 1 / r_m
        Row r{std::vector<double>(static_cast<std::size_t>(n), 0.0), mag(plus_sigma) / g.r_m - m1};
        for (int i = 0; i < nx; ++i) r.a[static_cast<std::size_t>(i)] = -(q20 * J[static_cast<std::size_t>(i)]).real() / g.r_m;
        point_rows.push_back(r);
      }
      if (g.lambda[k] > 0.0) {  // m1 lambda ||L + J dx|| <= Re(q19 (1 + L + J dx))
        JCone c;
        for (auto& r : c.G) r.assign(static_cast<std::size_t>(n), 0.0);
        const double lam = m1 * g.lambda[k];
        c.h = {mag(one_plus), lam * L.real(), lam * L.imag()};
        for (int i = 0; i < nx; ++i) {
          const cdouble Ji = J[static_cast<std::size_t>(i)];
          c.G[0][static_cast<std::size_t>(i)] = -(q19 * Ji).real();
          c.G[1][static_cast<std::size_t>(i)] = -lam * Ji.real();
          c.G[2][static_cast<std::size_t>(i)] = -lam * Ji.imag();
        }
        const double sc = 1.0 / std::max(mag(one_plus), 1e-300);
        for (double& v : c.h) v *= sc;
        for (auto& r : c.G)
          for (double& v : r) v *= sc;
        cones.push_back(c);
      }
    }
    // Constraint generation on the point rows (the box keeps every solution bounded).
    auto slack_row = [&](const Row& r, const std::vector<double>& z) {
      double v = r.h;
      for (int i = 0; i < n; ++i) v -= r.a[static_cast<std::size_t>(i)] * z[static_cast<std::size_t>(i)];
      return v;
    };
    auto slack_cone = [&](const JCone& c, const std::vector<double>& z) {
      std::array<double, 3> v = c.h;
      for (int q = 0; q < 3; ++q)
        for (int i = 0; i < n; ++i) v[static_cast<std::size_t>(q)] -= c.G[static_cast<std::size_t>(q)][static_cast<std::size_t>(i)] * z[static_cast<std::size_t>(i)];
      return v[0] - mag2(v[1], v[2]);
    };
    std::vector<char> in_r(point_rows.size(), 0), in_c(cones.size(), 0);
    {
      std::vector<std::size_t> order(point_rows.size());
      for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
      const std::size_t start = std::min<std::size_t>(order.size(), 64);
      std::nth_element(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(start), order.end(),
                       [&](std::size_t a, std::size_t b) { return point_rows[a].h < point_rows[b].h; });
      for (std::size_t i = 0; i < start; ++i) in_r[order[i]] = 1;
      std::vector<std::size_t> corder(cones.size());
      for (std::size_t i = 0; i < corder.size(); ++i) corder[i] = i;
      const std::size_t cstart = std::min<std::size_t>(corder.size(), 24);
      const std::vector<double> z0(static_cast<std::size_t>(n), 0.0);
      std::vector<double> cs(cones.size());
      for (std::size_t i = 0; i < cones.size(); ++i) cs[i] = slack_cone(cones[i], z0);
      std::nth_element(corder.begin(), corder.begin() + static_cast<std::ptrdiff_t>(cstart), corder.end(),
                       [&](std::size_t a, std::size_t b) { return cs[a] < cs[b]; });
      for (std::size_t i = 0; i < cstart; ++i) in_c[corder[i]] = 1;
      for (std::size_t i = 0; i < cones.size(); ++i)  // the rho cones (first ones, constant data) always
        if (i < blocks.size() && blocks[0].rho_cone) in_c[i] = in_c[i] || false;
    }
    std::vector<double> z(static_cast<std::size_t>(n), 0.0);
    bool solved = false;
    for (int round = 0; round < 20 && !solved; ++round) {
      std::vector<const Row*> rows;
      for (const Row& r : fixed_rows) rows.push_back(&r);
      for (std::size_t i = 0; i < point_rows.size(); ++i)
        if (in_r[i]) rows.push_back(&point_rows[i]);
      std::vector<const JCone*> cs;
      std::size_t n_rho = 0;
      for (std::size_t bi = 0; bi < blocks.size(); ++bi) n_rho += blocks[bi].rho_cone ? 1 : 0;
      for (std::size_t i = 0; i < cones.size(); ++i)
        if (i < n_rho || in_c[i]) cs.push_back(&cones[i]);
      socp::Problem p;
      p.c = Eigen::VectorXd::Zero(n);
      p.c(nx) = -1.0;
      p.A.resize(0, n);
      p.b.resize(0);
      const int m = static_cast<int>(rows.size() + 3 * cs.size());
      p.h = Eigen::VectorXd::Zero(m);
      p.num_nonneg = static_cast<int>(rows.size());
      p.soc_dims.assign(cs.size(), 3);
      std::vector<Eigen::Triplet<double>> t;
      int r = 0;
      for (const Row* row : rows) {
        for (int i = 0; i < n; ++i)
          if (row->a[static_cast<std::size_t>(i)] != 0.0) t.emplace_back(r, i, row->a[static_cast<std::size_t>(i)]);
        p.h(r++) = row->h;
      }
      for (const JCone* c : cs) {
        for (int q = 0; q < 3; ++q) {
          p.h(r + q) = c->h[static_cast<std::size_t>(q)];
          for (int i = 0; i < n; ++i)
            if (c->G[static_cast<std::size_t>(q)][static_cast<std::size_t>(i)] != 0.0)
              t.emplace_back(r + q, i, c->G[static_cast<std::size_t>(q)][static_cast<std::size_t>(i)]);
        }
        r += 3;
      }
      p.G.resize(m, n);
      p.G.setFromTriplets(t.begin(), t.end());
      ++out.socps;
      const socp::Result res = socp::solve(p, proposal_settings);
      if (res.status != socp::Status::Solved) {
        if (res.status != socp::Status::PrimalInfeasible) ++out.solver_failures;
        delta /= 4.0;
        return JointStep::Failed;
      }
      for (int i = 0; i < n; ++i) z[static_cast<std::size_t>(i)] = res.x(i);
      std::size_t added = 0;
      for (std::size_t i = 0; i < point_rows.size(); ++i)
        if (!in_r[i] && slack_row(point_rows[i], z) < 1e-9) { in_r[i] = 1; ++added; }
      for (std::size_t i = n_rho; i < cones.size(); ++i)
        if (!in_c[i] && slack_cone(cones[i], z) < 1e-9) { in_c[i] = 1; ++added; }
      solved = added == 0;
    }
    if (!solved || !(z[static_cast<std::size_t>(nx)] > 0.0)) {
      delta /= 4.0;
      // Solved on every row and cone with g <= 0: the linearized problem has no ascent in this box.
      return solved ? JointStep::Stationary : JointStep::Failed;
    }
    State best = s;
    bool full = false;
    for (const double tt : {1.0, 0.5, 0.25}) {
      Cascade c = s.c;
      for (std::size_t bi = 0; bi < blocks.size(); ++bi) {
        std::array<double, kMaxVars> x = blocks[bi].x;
        for (int i = 0; i < blocks[bi].nv; ++i)
          x[static_cast<std::size_t>(i)] += tt * z[static_cast<std::size_t>(offset[bi] + i)];
        c[bi] = section_of(blocks[bi], x, s.c[bi]);
      }
      bool floors = true;
      for (std::size_t bi = 0; bi < blocks.size(); ++bi) floors = floors && keeps_floor(blocks[bi], c[bi]);
      State cand = make_state(std::move(c));
      if (floors && std::isfinite(cand.alpha) && cand.alpha > best.alpha && stability_families_hold(g, cand.L, 0.0) &&
          cascade_params_22(cand.c, g.beta) <= 0.0 && siso_winding_unchanged(g, cand.c, cand.L)) {
        full = full || tt == 1.0;
        best = std::move(cand);
      }
    }
    if (!(best.alpha > s.alpha * (1.0 + 1e-12))) {
      delta /= 4.0;
      return JointStep::Failed;
    }
    accept(s, std::move(best));
    delta = full ? std::min(2.0 * delta, kJointDeltaMax) : delta / 2.0;
    ++out.joint_taken;
    return JointStep::Taken;
  }

  // The best start for a new section among `candidates` (each appended to s.c, the rest fixed): the
  // one with the largest alpha whose eqs. 20-22 hold with margin; the identity is always one of them.
  void start_section(State& s, const std::vector<FilterSection>& candidates, const FilterSection& identity) {
    Cascade c = s.c;
    c.push_back(identity);
    State best = make_state(c);
    bool from_scan = false;
    // The points in the order most likely to abandon a candidate first: the start's tightest points of
    // eq. 19 first, and each point that abandoned a candidate moved to the front. The order only decides
    // how soon a candidate that cannot beat the best is abandoned: a candidate survives iff its min over
    // every point exceeds the best (the min is exact in any order), and a survivor's L and alpha are
    // computed at every point as before, bit for bit.
    std::vector<std::size_t> order(g.size());
    for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
    {
      std::vector<double> room(g.size(), INFINITY);
      for (std::size_t k = 0; k < g.size(); ++k)
        if (g.d[k] > 0.0) room[k] = mag(1.0 + s.L[k]) / g.d[k];
      std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return room[a] < room[b]; });
    }
    std::vector<cdouble> L(g.size());
    for (const FilterSection& cand : candidates) {
      ++out.seed_points;
      double a = INFINITY;
      bool ok = true;
      std::size_t i = 0;
      for (; i < order.size() && ok; ++i) {
        const std::size_t k = order[i];
        L[k] = s.L[k] * section_frf(cand, g.w_rad_s[k]);
        if (g.d[k] > 0.0) a = std::min(a, mag(1.0 + L[k]) / g.d[k]);
        ok = a > best.alpha;  // cannot beat the best any more: abandon the point
      }
      if (!ok) {
        std::rotate(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(i - 1), order.begin() + static_cast<std::ptrdiff_t>(i));
        continue;
      }
      if (!stability_families_hold(g, L, kSeedMargin)) continue;
      Cascade cc = s.c;
      cc.push_back(cand);
      if (cascade_params_22(cc, g.beta) > 0.0 || !siso_winding_unchanged(g, cc, L, kSeedMargin)) continue;
      best.c = std::move(cc);
      best.L = L;
      best.alpha = a;
      from_scan = true;
    }
    if (from_scan) ++out.seeds_used;
    accept(s, std::move(best));
  }

  // Candidate starts of a new peak at line w_l: rho = i / 10, rho / eta = beta (1e3)^(j / 9), and
  // omega at 5 points of its band when tuned (else the line).
  std::vector<FilterSection> peak_candidates(double w_line) const {
    std::vector<FilterSection> v;
    const double B = o.cascade.omega_band;
    std::vector<double> omegas = {w_line};
    if (o.cascade.tune_omega) omegas = {w_line * (1.0 - B), w_line * (1.0 - B / 2), w_line, w_line * (1.0 + B / 2), w_line * (1.0 + B)};
    const double m1 = 1.0 + kSeedMargin;
    // Starts resolved by the FRF points themselves (the sweeps may go narrower, down to eta_floor).
    const double eta_min = eta_resolved(g, w_line, kResolvedSpacings);
    for (double w : omegas)
      for (int i = 1; i <= 10; ++i)
        for (int j = 0; j < 10; ++j) {
          const double rho = i / 10.0, gain = g.beta * m1 * std::pow(1e3, j / 9.0);
          FilterSection f = FilterSection::peak(PeakFilter{w, rho, rho / gain}, w_line);
          if (f.eta < eta_min) continue;
          v.push_back(f);
        }
    return v;
  }

  std::vector<FilterSection> lead_candidates() const {
    std::vector<FilterSection> v;
    const double lo = o.cascade.compensator_band[0] * w_ref, hi = o.cascade.compensator_band[1] * w_ref;
    const double R = o.cascade.compensator_max_ratio;
    for (int i = 0; i < 12; ++i) {
      const double wm = lo * std::pow(hi / lo, i / 11.0);
      for (double ratio : {1.0 / R, 1.0 / std::sqrt(R), std::sqrt(R), R}) {
        const double wz = wm / std::sqrt(ratio), wp = wm * std::sqrt(ratio);
        if (wz < lo || wz > hi || wp < lo || wp > hi) continue;
        v.push_back(FilterSection::lead(wz, wp));
      }
    }
    return v;
  }

  // The next line: the largest local maximum of the predicted error spectrum |d| / |1 + L| (where
  // eq. 19 binds first) outside every peak section's band (x (1 + 2 band + 2 %)), refined by a
  // parabola in log-log as the paper's peak; 0 if there is none.
  double next_line(const State& s) const {
    const std::size_t n = g.size();
    std::vector<double> e(n);
    for (std::size_t k = 0; k < n; ++k) e[k] = g.d[k] / std::abs(1.0 + s.L[k]);
    const double sep = 1.0 + 2.0 * o.cascade.omega_band + 0.02;
    double best = 0.0, f_best = 0.0;
    for (std::size_t k = 1; k + 1 < n; ++k) {
      if (!(e[k] > e[k - 1] && e[k] >= e[k + 1]) || !(e[k] > best)) continue;
      const double f = g.freq_hz[k];
      if (o.peak_band_hz && (f < (*o.peak_band_hz)[0] || f > (*o.peak_band_hz)[1])) continue;
      bool free = true;
      for (const FilterSection& sec : s.c)
        if (sec.kind == FilterSection::Kind::Peak) {
          const double fl = sec.line_omega_rad_s / (2.0 * M_PI);
          free = free && (f > fl * sep || f < fl / sep);
        }
      if (!free) continue;
      best = e[k];
      f_best = f;
      if (e[k - 1] > 0.0 && e[k + 1] > 0.0) {
        const double x = parabola_vertex(std::log(g.freq_hz[k - 1]), std::log(e[k - 1]), std::log(f), std::log(e[k]),
                                         std::log(g.freq_hz[k + 1]), std::log(e[k + 1]));
        if (std::isfinite(x) && x > std::log(g.freq_hz[k - 1]) && x < std::log(g.freq_hz[k + 1])) f_best = std::exp(x);
      }
    }
    return f_best;
  }

  void stage(const State& s, const std::string& what) {
    out.stages.push_back({what, s.alpha, static_cast<int>(s.c.size())});
  }
};

// Exactly the same sections (every coefficient bit-equal).
bool same_sections(const Cascade& a, const Cascade& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const FilterSection &x = a[i], &y = b[i];
    if (x.kind != y.kind || x.omega_rad_s != y.omega_rad_s || x.rho != y.rho || x.eta != y.eta ||
        x.line_omega_rad_s != y.line_omega_rad_s || x.w_z_rad_s != y.w_z_rad_s || x.w_p_rad_s != y.w_p_rad_s)
      return false;
  }
  return true;
}

// A section that is the identity on every FRF point (|F - 1| <= 1e-12) does nothing: dropped.
bool is_identity(const DesignGrid& g, const FilterSection& s) {
  for (std::size_t k = 0; k < g.size(); ++k)
    if (std::abs(section_frf(s, g.w_rad_s[k]) - 1.0) > 1e-12) return false;
  return true;
}

}  // namespace

CascadeSummary design_cascade(const DesignGrid& g, const PeakFilter& single, double single_alpha,
                              const Options& options) {
  if (!options.cascade.enabled()) throw std::invalid_argument("design_cascade: no cascade asked for (options.cascade)");
  const auto t0 = Clock::now();
  CascadeSummary out;
  Designer d{g, options, 1.0, out};
  d.w_ref = g.f_c_hz ? 2.0 * M_PI * *g.f_c_hz : 2.0 * M_PI * std::sqrt(g.freq_hz.front() * g.freq_hz.back());
  State s = d.make_state({FilterSection::peak(single, g.omega_rad_s)});
  if (!(s.alpha >= single_alpha * (1.0 - 1e-9)))
    throw std::logic_error("design_cascade: the single filter supports less than its design's alpha");
  out.alpha_single = s.alpha;
  const State single_state = s;
  const bool paper_unresolved = !siso_winding_unchanged(g, s.c, s.L);
  if (paper_unresolved) {
    // The paper's filter cannot be shown to keep the axis' Nyquist count on this grid, so no cascade
    // contains it: the growth starts from the best resolvable filter on its line (the scan) or the
    // identity, and the result replaces the paper's filter only where its alpha is larger.
    out.notes.push_back("the paper's filter's own Nyquist count cannot be resolved on the FRF grid (a phase step "
                        "of (1 + L) / (1 + L0) near 180 degrees): the cascade starts from a resolvable filter");
    State start = d.make_state({});
    d.start_section(start, d.peak_candidates(g.omega_rad_s), FilterSection::peak(PeakFilter{g.omega_rad_s, 0.0, 0.0},
                                                                                  g.omega_rad_s));
    s = std::move(start);
    d.stage(single_state, "single filter (paper)");
    d.stage(s, "resolvable start");
  } else {
    d.accept(s, s);  // the start: the paper's filter, checked directly like every iterate
    d.stage(s, "single filter (paper)");
  }
  const State paper = s;
  if (options.cascade.tune_omega && paper_unresolved) {
    d.sweep(s);
    d.stage(s, "omega tuned");
  } else if (options.cascade.tune_omega) {
    // The paper's filter with omega free in its band, from itself and from the best point of the
    // scanned (omega, rho, rho / eta) space (the plane scan generalized); the better is kept.
    State scan = d.make_state({});
    d.start_section(scan, d.peak_candidates(g.omega_rad_s), FilterSection::peak(single, g.omega_rad_s));
    d.sweep(s);
    if (scan.alpha > s.alpha) {
      d.sweep(scan);
      if (scan.alpha > s.alpha) s = std::move(scan);
    }
    d.stage(s, "omega tuned");
  }
  // Growth from a start: the compensator (one lead/lag) and peaks on further lines.
  using Stages = std::vector<CascadeStage>;
  auto add_compensator_once = [&](State& st, Stages& stages) {
    if (std::any_of(st.c.begin(), st.c.end(), [](const FilterSection& f) { return f.kind == FilterSection::Kind::Lead; }))
      return;
    State grown = st;
    d.start_section(grown, d.lead_candidates(), FilterSection::lead(d.w_ref, d.w_ref));
    d.sweep(grown);
    if (grown.alpha > st.alpha * (1.0 + kSweepTol)) {
      st = std::move(grown);
      stages.push_back({"compensator", st.alpha, static_cast<int>(st.c.size())});
    } else {
      out.notes.push_back("the compensator raises alpha by less than 0.1 % here: not added");
    }
  };
  const bool auto_k = options.cascade.filters == 0;
  const int k_max = auto_k ? kMaxCascadeFilters : options.cascade.filters;
  auto peaks_of = [](const State& st) {
    return static_cast<int>(std::count_if(st.c.begin(), st.c.end(),
                                          [](const FilterSection& f) { return f.kind == FilterSection::Kind::Peak; }));
  };
  auto add_peaks_once = [&](State& st, Stages& stages) {
    for (int tries = 0; peaks_of(st) < k_max && tries < k_max; ++tries) {
      const double f_line = d.next_line(st);
      if (!(f_line > 0.0)) {
        out.notes.push_back("no further line for peak " + std::to_string(peaks_of(st) + 1) +
                            " (every local maximum of |d| / |1 + L| lies in another peak's band)");
        return;
      }
      const double w_line = 2.0 * M_PI * f_line;
      State grown = st;
      d.start_section(grown, d.peak_candidates(w_line), FilterSection::peak(PeakFilter{w_line, 0.0, 0.0}, w_line));
      // The new peak (appended last) must be resolved by the data (eta_floor).
      auto unresolved = [&] {
        const auto added = std::find_if(grown.c.rbegin(), grown.c.rend(), [&](const FilterSection& f) {
          return f.kind == FilterSection::Kind::Peak && f.line_omega_rad_s == w_line;
        });
        if (added == grown.c.rend() || !(added->eta < eta_resolved(g, w_line))) return false;
        out.notes.push_back("peak " + std::to_string(peaks_of(st) + 1) + " at " + g4(f_line) + " Hz ends with eta " +
                            g4(added->eta) + ", narrower than the FRF points resolve (eta >= " +
                            g4(eta_resolved(g, w_line)) + ", half an FRF interval): not added");
        return true;
      };
      d.sweep(grown);
      if (unresolved()) return;
      if (!(grown.alpha > st.alpha * (auto_k ? options.alpha_stop_ratio : 1.0 + kSweepTol))) {
        out.notes.push_back("peak " + std::to_string(peaks_of(st) + 1) + " at " + g4(f_line) +
                            " Hz raises alpha by less than " + (auto_k ? "alpha_stop_ratio" : std::string("0.1 %")) +
                            " here: not added");
        return;  // the next line would be the same one
      }
      st = std::move(grown);
      stages.push_back({"peak " + std::to_string(peaks_of(st)) + " at " + g4(f_line) + " Hz", st.alpha,
                        static_cast<int>(st.c.size())});
    }
  };
  // Each growth step is a deterministic function of the cascade it starts from, and grow() can ask for
  // the same step twice (the other order starts where the first did when its first step added
  // nothing): every step's outcome is kept and reused (same sections in: same state and stages out;
  // its notes are not repeated).
  struct Step {
    int op;
    Cascade from;
    State to;
    Stages stages;
  };
  std::vector<Step> done;
  auto memoized = [&](int op, auto&& step) {
    return [&, op, step](State& st, Stages& stages) {
      for (const Step& m : done)
        if (m.op == op && same_sections(m.from, st.c)) {
          st = m.to;
          stages.insert(stages.end(), m.stages.begin(), m.stages.end());
          return;
        }
      Step m{op, st.c, {}, {}};
      step(st, m.stages);
      m.to = st;
      stages.insert(stages.end(), m.stages.begin(), m.stages.end());
      done.push_back(std::move(m));
    };
  };
  const auto add_compensator = memoized(0, add_compensator_once);
  const auto add_peaks = memoized(1, add_peaks_once);
  // Peaks, the compensator, peaks again; where that leaves a section out, also the other order (the
  // compensator may be what gives a further peak room, or a peak what makes the compensator pay).
  auto grow = [&](const State& start, Stages& stages) {
    State st = start;
    add_peaks(st, stages);
    if (options.cascade.compensator) {
      add_compensator(st, stages);
      add_peaks(st, stages);
      const bool has_compensator = std::any_of(st.c.begin(), st.c.end(), [](const FilterSection& f) {
        return f.kind == FilterSection::Kind::Lead;
      });
      // Every section asked for is in: the other order is not tried. Where only peaks were left out
      // (their lines refused) it still is: on the default scenario it finds 2.2 against 0.95 (K = 3).
      if (has_compensator && peaks_of(st) == k_max) return st;
      Stages other;
      State alt = start;
      add_compensator(alt, other);
      add_peaks(alt, other);
      if (alt.alpha > st.alpha) {
        st = std::move(alt);
        stages = std::move(other);
      }
    }
    return st;
  };
  if (options.cascade.compensator || options.cascade.filters != 1) {
    // A tuned single filter may have gone to cover two lines, which blocks a second filter on one of
    // them (each alone lowers alpha): the growth starts from the paper's filter at its own line (the
    // sweeps tune it again), and the tuned single filter stays where the cascade does no better.
    std::vector<CascadeStage> st_a;
    State from_a = grow(paper, st_a);
    if (from_a.alpha > s.alpha) {
      s = std::move(from_a);
      out.stages.insert(out.stages.end(), st_a.begin(), st_a.end());
    } else {
      out.notes.push_back("no section beyond the first raises alpha");
    }
  }
  if (paper_unresolved && !(s.alpha > single_state.alpha)) {
    out.notes.push_back("no resolvable cascade supports more than the paper's filter: it stays the design");
    s = single_state;
  }
  // Sections that ended as the identity (e.g. a peak whose rho = eta = 0 never moved) do nothing.
  Cascade kept;
  for (std::size_t j = 0; j < s.c.size(); ++j)
    if (j == 0 || !is_identity(g, s.c[j])) kept.push_back(s.c[j]);
  if (kept.size() != s.c.size()) s = d.make_state(kept);
  out.sections = s.c;
  out.alpha = s.alpha * (1.0 - 1e-12);
  out.time_s = std::chrono::duration<double>(Clock::now() - t0).count();
  return out;
}


CascadeSummary grow_cascade(const DesignGrid& g, const Cascade& running, const Options& options, double line_hz) {
  const auto t0 = Clock::now();
  CascadeSummary out;
  Designer d{g, options, 1.0, out};
  d.w_ref = g.f_c_hz ? 2.0 * M_PI * *g.f_c_hz : 2.0 * M_PI * std::sqrt(g.freq_hz.front() * g.freq_hz.back());
  State s = d.make_state(running);
  out.alpha_single = s.alpha;
  out.sections = running;
  out.alpha = s.alpha * (1.0 - 1e-12);
  const ConstraintCheck chk = check_cascade(g, s.c, out.alpha, 1e-9, options.active_tol);
  if (!chk.holds() || !siso_winding_unchanged(g, s.c, s.L)) {
    out.notes.push_back("the running cascade does not meet eqs. 19-22 or keep the Nyquist count on this grid (" +
                        chk.violation_summary() + "): not grown");
    out.time_s = std::chrono::duration<double>(Clock::now() - t0).count();
    return out;
  }
  d.stage(s, "running cascade");
  const int peaks = static_cast<int>(std::count_if(s.c.begin(), s.c.end(), [](const FilterSection& f) {
    return f.kind == FilterSection::Kind::Peak;
  }));
  // A given line is usually an FRF point; there the identity start (rho = eta = 0) would be 0 / 0:
  // it is moved off the point by 1e-9 (relative), far inside every band.
  const double f_line = peaks >= kMaxCascadeFilters ? 0.0 : line_hz > 0.0 ? line_hz * (1.0 + 1e-9) : d.next_line(s);
  if (!(f_line > 0.0)) {
    out.notes.push_back(peaks < kMaxCascadeFilters ? "no line outside the running sections' bands" : "the cascade is full");
  } else {
    const double w_line = 2.0 * M_PI * f_line;
    State grown = s;
    d.start_section(grown, d.peak_candidates(w_line), FilterSection::peak(PeakFilter{w_line, 0.0, 0.0}, w_line));
    // Only the new section moves: the running ones stay as they run. Not a joint sweep: the running
    // designer's errors come with the running filters removed by eq. 29 under a gain cap, which
    // understates the lines they suppress, and a joint sweep would trade their suppression away.
    for (int it = 0; it < options.cascade.max_sweeps && d.improve_block(grown, grown.c.size() - 1); ++it) {
    }
    const auto added = std::find_if(grown.c.rbegin(), grown.c.rend(), [&](const FilterSection& f) {
      return f.kind == FilterSection::Kind::Peak && f.line_omega_rad_s == w_line;
    });
    if (added == grown.c.rend() || is_identity(g, *added)) {
      out.notes.push_back("a peak at " + g4(f_line) + " Hz does not raise alpha with the running sections");
    } else if (added->eta < eta_resolved(g, w_line)) {
      out.notes.push_back("a peak at " + g4(f_line) + " Hz ends narrower than the FRF points resolve (eta < half an FRF interval): not added");
    } else if (!(grown.alpha > s.alpha * (1.0 + kSweepTol))) {
      out.notes.push_back("a peak at " + g4(f_line) + " Hz raises alpha by less than 0.1 %: not added");
    } else {
      s = std::move(grown);
      d.stage(s, "peak " + std::to_string(peaks + 1) + " at " + g4(f_line) + " Hz");
    }
  }
  out.sections = s.c;
  out.alpha = s.alpha * (1.0 - 1e-12);
  out.time_s = std::chrono::duration<double>(Clock::now() - t0).count();
  return out;
}

}  // namespace scantwin::designer
