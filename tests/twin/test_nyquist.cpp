// The twin's FRF stability count (twin/nyquist.h) and its filter chains (twin/filter_chain.h),
// against independent computations: the realized section's own FRF, the chain's state space, and
// the closed-loop poles of scalar loops as polynomial roots (Tustin written out here).
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <random>

#include "twin/filter_chain.h"
#include "twin/lti.h"
#include "twin/nyquist.h"
#include "twin/peak_filter_section.h"

using namespace scantwin;
using namespace scantwin::twin;

namespace {
constexpr double kTs = 1e-4;

// Polynomial in z, highest power first.
using Poly = std::vector<double>;
Poly mul(const Poly& a, const Poly& b) {
  Poly r(a.size() + b.size() - 1, 0.0);
  for (std::size_t i = 0; i < a.size(); ++i)
    for (std::size_t j = 0; j < b.size(); ++j) r[i + j] += a[i] * b[j];
  return r;
}
Poly add(Poly a, Poly b) {
  if (a.size() < b.size()) std::swap(a, b);
  for (std::size_t i = 0; i < b.size(); ++i) a[a.size() - b.size() + i] += b[i];
  return a;
}
// Roots outside the unit circle, from the companion matrix.
int roots_outside(const Poly& p) {
  const int n = static_cast<int>(p.size()) - 1;
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(n, n);
  for (int j = 0; j < n; ++j) M(0, j) = -p[j + 1] / p[0];
  for (int i = 1; i < n; ++i) M(i, i - 1) = 1.0;
  const Eigen::VectorXcd ev = Eigen::EigenSolver<Eigen::MatrixXd>(M, false).eigenvalues();
  int u = 0;
  for (Eigen::Index i = 0; i < ev.size(); ++i) u += std::abs(ev(i)) > 1.0 ? 1 : 0;
  return u;
}
// s^2 + 2 zeta omega s + omega^2 under s = c (z - 1) / (z + 1), times (z + 1)^2.
Poly tustin_quadratic(double omega, double zeta, double c) {
  return {c * c + 2 * zeta * omega * c + omega * omega, 2 * omega * omega - 2 * c * c,
          c * c - 2 * zeta * omega * c + omega * omega};
}
double prewarp(double omega) { return omega / std::tan(0.5 * omega * kTs); }

std::vector<double> grid(double lo, double hi, int n) {
  std::vector<double> f(n);
  for (int i = 0; i < n; ++i) f[i] = lo * std::pow(hi / lo, static_cast<double>(i) / (n - 1));
  return f;
}
// The discrete integrator loop a / (z - 1) on the grid, with `delay` samples more (a / (z^d (z - 1))).
std::vector<cdouble> integrator_loop(const std::vector<double>& f, double a, int delay = 0) {
  std::vector<cdouble> L;
  for (double fk : f) {
    const cdouble z = std::exp(cdouble(0.0, 2 * M_PI * fk * kTs));
    L.push_back(a / (std::pow(z, delay) * (z - 1.0)));
  }
  return L;
}
// Its denominator z^d (z - 1).
Poly integrator_den(int delay) {
  Poly p = {1.0, -1.0};
  for (int i = 0; i < delay; ++i) p.push_back(0.0);
  return p;
}
}  // namespace

TEST(FilterChain, PeakSectionModelIsTheTwinsRealizedSection) {
  const PeakFilter p{2 * M_PI * 6.5, 0.3, 0.003};
  const FilterSectionModel m = peak_filter_section_model(p, kTs);
  const PeakFilterSection running(p, kTs);
  for (double f : grid(0.5, 4900.0, 400)) {
    const double w = 2 * M_PI * f;
    const cdouble ref = peak_filter_section_frf(p, kTs, w);
    EXPECT_LT(std::abs(m.frf(w, kTs) - ref), 1e-9 * std::abs(ref)) << f;
    EXPECT_LT(std::abs(running.frf(w) - ref), 1e-9 * std::abs(ref)) << f;
  }
  EXPECT_NEAR(std::abs(m.frf(p.omega_rad_s, kTs)), p.rho / p.eta, 1e-6 * p.rho / p.eta) << "prewarped at omega";
  const auto ft = filter_chain_features({m}, kTs);
  ASSERT_EQ(ft.size(), 2u);
  for (const auto& x : ft) {
    EXPECT_NEAR(x.w_rad_s, p.omega_rad_s, 1e-3 * p.omega_rad_s);
    EXPECT_NEAR(x.width_rad_s, p.eta * p.omega_rad_s, 0.01 * p.eta * p.omega_rad_s);
  }
}

TEST(FilterChain, StateSpaceOfAChainHasTheChainsResponse) {
  const FilterChain chain = {peak_filter_section_model({2 * M_PI * 12.0, 0.5, 0.05}, kTs),
                             peak_filter_section_model({2 * M_PI * 80.0, 0.1, 0.01}, kTs),
                             peak_filter_section_model({2 * M_PI * 300.0, 0.9, 0.3}, kTs)};
  const DiscreteStateSpace ss = filter_chain_state_space(chain, kTs);
  ASSERT_EQ(ss.states(), 6);
  for (double f : grid(1.0, 4000.0, 200)) {
    const double w = 2 * M_PI * f;
    const cdouble a = filter_chain_frf(chain, w, kTs);
    cdouble b = 1.0;
    for (const auto& s : chain) b *= s.frf(w, kTs);
    const cdouble c = frequency_response(ss, w)(0, 0);  // twin/lti.h: C (zI - A)^-1 B + D
    EXPECT_LT(std::abs(a - b), 1e-12 * std::abs(b));
    EXPECT_LT(std::abs(c - a), 1e-7 * std::abs(a)) << f;
  }
  const DiscreteStateSpace none = filter_chain_state_space({}, kTs);
  EXPECT_EQ(none.states(), 0);
  EXPECT_EQ(none.D(0, 0), 1.0);
}

// Scalar loop L0 = a / (z^d (z - 1)) (stable for the a used), peak filters in series: the closed-loop
// polynomial z^d (z - 1) den_F(z) + a num_F(z) with F's Tustin polynomials written out here; its roots
// outside the unit circle are the unstable poles the count must find (0 without the filter).
TEST(Nyquist, ScalarIntegratorLoopCountsTheRootsOfItsClosedLoopPolynomial) {
  const std::vector<double> f = grid(0.05, 4500.0, 2000);
  const double a = 0.5;  // crossover near 800 Hz; with one sample of delay -180 deg at 1667 Hz
  const std::array<std::vector<cdouble>, 2> loops = {integrator_loop(f, a, 0), integrator_loop(f, a, 1)};
  std::mt19937_64 rng(2026);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  int unstable = 0, stable = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const int d = trial % 2;
    const int n_sec = 1 + static_cast<int>(u01(rng) * 2.0);  // 1 or 2 sections
    FilterChain chain;
    Poly num = {1.0}, den = {1.0};
    for (int i = 0; i < n_sec; ++i) {
      const double omega = 2 * M_PI * 100.0 * std::pow(25.0, u01(rng));  // 100 .. 2500 Hz
      const double rho = std::pow(10.0, -2.0 + 2.0 * u01(rng));
      const double eta = rho / std::pow(10.0, 0.1 + 2.0 * u01(rng));
      chain.push_back(peak_filter_section_model({omega, rho, eta}, kTs));
      num = mul(num, tustin_quadratic(omega, rho, prewarp(omega)));
      den = mul(den, tustin_quadratic(omega, eta, prewarp(omega)));
    }
    const Poly cl = add(mul(integrator_den(d), den), mul({a}, num));
    const int truth = roots_outside(cl);
    const WindingCount w = siso_winding_change(f, loops[d], chain, kTs);
    ASSERT_TRUE(w.resolved) << w.problem;
    EXPECT_EQ(w.unstable_poles_added(), truth) << "trial " << trial << ": " << w.summary();
    EXPECT_LT(w.max_phase_step_rad, NyquistOptions{}.max_phase_step_rad + 1e-12);
    (truth > 0 ? unstable : stable)++;
  }
  // Both outcomes occur (the test sees the count change, not only 0).
  EXPECT_GT(unstable, 10);
  EXPECT_GT(stable, 10);
}

// Six decoupled copies of scalar loops: the MIMO count is the sum of the axes' counts, each the
// number of its polynomial's roots outside the circle.
TEST(Nyquist, DiagonalMimoCountIsTheSumOfItsAxes) {
  const std::vector<double> f = grid(0.05, 4500.0, 1500);
  const std::array<double, kNumAxes> a = {0.5, 0.3, 0.4, 0.5, 0.4, 0.5};
  std::vector<Mat6c> L0(f.size(), Mat6c::Zero());
  std::array<std::vector<cdouble>, kNumAxes> Ll;
  for (int l = 0; l < kNumAxes; ++l) {
    Ll[l] = integrator_loop(f, a[l], 1);
    for (std::size_t k = 0; k < f.size(); ++k) L0[k](l, l) = Ll[l][k];
  }
  // Axes y and ty: high peaks where their loop's phase is -180 deg (1667 Hz, unstable); tz: a mild one.
  const std::array<PeakFilter, 3> p = {PeakFilter{2 * M_PI * 1667.0, 0.1, 0.002}, PeakFilter{2 * M_PI * 50.0, 0.2, 0.1},
                                       PeakFilter{2 * M_PI * 1600.0, 0.05, 0.001}};
  const std::array<int, 3> axis = {1, 2, 5};
  std::array<FilterChain, kNumAxes> chains;
  int truth = 0;
  for (int i = 0; i < 3; ++i) {
    const int l = axis[i];
    chains[l] = {peak_filter_section_model(p[i], kTs)};
    const Poly cl = add(mul(integrator_den(1), tustin_quadratic(p[i].omega_rad_s, p[i].eta, prewarp(p[i].omega_rad_s))),
                        mul({a[l]}, tustin_quadratic(p[i].omega_rad_s, p[i].rho, prewarp(p[i].omega_rad_s))));
    const int ul = roots_outside(cl);
    const WindingCount s = siso_winding_change(f, Ll[l], chains[l], kTs);
    ASSERT_TRUE(s.resolved) << s.problem;
    EXPECT_EQ(s.unstable_poles_added(), ul) << axis_name(l);
    truth += ul;
  }
  ASSERT_GE(truth, 4) << "test premise: two unstable axes";
  const WindingCount m = mimo_winding_change(f, L0, chains, kTs);
  ASSERT_TRUE(m.resolved) << m.problem;
  EXPECT_EQ(m.unstable_poles_added(), truth) << m.summary();
}

// A peak far narrower than the grid spacing (width 8e-5 Hz, grid steps 0.5 %, ~8 Hz there; |F - 1| ~ 0.1
// at the neighbouring grid points) where the loop a / (z (z - 1)) has -180 deg: the refinement
// around its poles still finds the two unstable poles (and the roots agree).
TEST(Nyquist, ANarrowPeakBetweenGridPointsIsResolvedByRefinement) {
  const std::vector<double> f = grid(0.05, 4500.0, 2300);
  const double a = 0.5;
  const PeakFilter p{2 * M_PI * 1666.0, 5e-4, 5e-6};
  const FilterChain chain = {peak_filter_section_model(p, kTs)};
  const Poly cl = add(mul(integrator_den(1), tustin_quadratic(p.omega_rad_s, p.eta, prewarp(p.omega_rad_s))),
                      mul({a}, tustin_quadratic(p.omega_rad_s, p.rho, prewarp(p.omega_rad_s))));
  ASSERT_EQ(roots_outside(cl), 2) << "test premise: a gain of 100 where L0 = -0.5 destabilizes";
  const WindingCount w = siso_winding_change(f, integrator_loop(f, a, 1), chain, kTs);
  ASSERT_TRUE(w.resolved) << w.problem;
  EXPECT_EQ(w.unstable_poles_added(), 2) << w.summary();
  EXPECT_GT(w.evaluations, static_cast<long>(f.size()) + 100) << "it refined";
}

TEST(Nyquist, RefusesWhatTheDataCannotDecide) {
  const double a = 0.5;
  const FilterChain chain = {peak_filter_section_model({2 * M_PI * 300.0, 0.3, 0.03}, kTs)};
  {  // the grid starts where the loop gain is already below 1: no closure below it
    const auto f = grid(900.0, 4500.0, 500);
    const WindingCount w = siso_winding_change(f, integrator_loop(f, a), chain, kTs);
    EXPECT_FALSE(w.resolved);
    EXPECT_NE(w.problem.find("too low to close the contour below"), std::string::npos) << w.problem;
  }
  {  // the grid ends where the loop gain is still high (|L0(100 Hz)| = 8)
    const auto f = grid(0.05, 100.0, 1500);
    const FilterChain low = {peak_filter_section_model({2 * M_PI * 30.0, 0.3, 0.03}, kTs)};
    const WindingCount w = siso_winding_change(f, integrator_loop(f, a), low, kTs);
    EXPECT_FALSE(w.resolved);
    EXPECT_NE(w.problem.find("too high to close the contour above"), std::string::npos) << w.problem;
  }
  {  // the grid ends just above a wide filter: |F - 1| ~ 3.8 at its last point, 320 Hz
    const auto f = grid(0.05, 320.0, 1500);
    const FilterChain wide = {peak_filter_section_model({2 * M_PI * 300.0, 1.0, 0.2}, kTs)};
    const WindingCount w = siso_winding_change(f, integrator_loop(f, 0.05), wide, kTs);  // |L0(320 Hz)| = 0.25
    EXPECT_FALSE(w.resolved);
    EXPECT_NE(w.problem.find("does not reach far enough above the filters"), std::string::npos) << w.problem;
  }
  {  // an FRF too coarse for the loop itself: a delay of 20 ms on 40 points
    const auto f = grid(0.05, 4500.0, 40);
    std::vector<cdouble> L = integrator_loop(f, a);
    for (std::size_t k = 0; k < f.size(); ++k) L[k] *= std::exp(cdouble(0.0, -2 * M_PI * f[k] * 0.02));
    const WindingCount w = siso_winding_change(f, L, chain, kTs);
    EXPECT_FALSE(w.resolved);
    EXPECT_NE(w.problem.find("does not resolve the loop without filters"), std::string::npos) << w.problem;
  }
  {  // a filter section with a pole outside the unit circle: the count's premise does not hold
    FilterSectionModel bad = peak_filter_section_model({2 * M_PI * 300.0, 0.3, 0.03}, kTs);
    bad.delta(0, 0) = bad.delta(1, 1) = 1e-3;
    const auto f = grid(0.05, 4500.0, 500);
    const WindingCount w = siso_winding_change(f, integrator_loop(f, a), {bad}, kTs);
    EXPECT_FALSE(w.resolved);
    EXPECT_NE(w.problem.find("outside the unit circle"), std::string::npos) << w.problem;
  }
  {  // no filter: nothing to count
    const auto f = grid(0.05, 4500.0, 50);
    const WindingCount w = siso_winding_change(f, integrator_loop(f, a), {}, kTs);
    EXPECT_TRUE(w.resolved);
    EXPECT_EQ(w.encirclement_change, 0);
  }
  const auto f = grid(1.0, 100.0, 10);
  std::vector<cdouble> L(f.size(), 1.0);
  L[3] = NAN;
  EXPECT_THROW(siso_winding_change(f, L, chain, kTs), std::invalid_argument);
  EXPECT_THROW(siso_winding_change(grid(1.0, 6000.0, 10), std::vector<cdouble>(10, 1.0), chain, kTs),
               std::invalid_argument);
  NyquistOptions o;
  o.max_closure_bound = 1.5;
  EXPECT_THROW(o.validate(), std::invalid_argument);
}
