// Independent checks of twin/lti: closed-form ZOH, exact discrete FRFs, Tustin by substitution.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>

#include "twin/lti.h"

using namespace scantwin::twin;
using cd = std::complex<double>;

namespace {
constexpr double kPi = 3.14159265358979323846;

// x'' = u, y = x.
StateSpace double_integrator() {
  StateSpace s{Eigen::MatrixXd(2, 2), Eigen::MatrixXd(2, 1), Eigen::MatrixXd(1, 2), Eigen::MatrixXd::Zero(1, 1)};
  s.A << 0, 1, 0, 0;
  s.B << 0, 1;
  s.C << 1, 0;
  return s;
}
}  // namespace

TEST(Lti, ZohDoubleIntegratorMatchesClosedForm) {
  // x'' = u: Ad = [[1, T], [0, 1]], Bd = [T^2/2, T]^T (exact).
  const StateSpace s = double_integrator();
  const double T = 1e-4;
  const DiscreteStateSpace d = zoh_discretize(s, T);
  EXPECT_NEAR(d.A(0, 0), 1.0, 1e-15);
  EXPECT_NEAR(d.A(0, 1), T, 1e-18);
  EXPECT_NEAR(d.A(1, 0), 0.0, 1e-18);
  EXPECT_NEAR(d.A(1, 1), 1.0, 1e-15);
  EXPECT_NEAR(d.B(0, 0), T * T / 2, 1e-22);
  EXPECT_NEAR(d.B(1, 0), T, 1e-18);
  EXPECT_EQ(d.Ts_s, T);
}

TEST(Lti, ZohFirstOrderMatchesClosedForm) {
  // x' = -a x + b u: Ad = e^{-aT}, Bd = b (1 - e^{-aT}) / a.
  const double a = 250.0, b = 3.0, T = 2e-3;
  StateSpace s{Eigen::MatrixXd::Constant(1, 1, -a), Eigen::MatrixXd::Constant(1, 1, b),
               Eigen::MatrixXd::Constant(1, 1, 1.0), Eigen::MatrixXd::Zero(1, 1)};
  const DiscreteStateSpace d = zoh_discretize(s, T);
  EXPECT_NEAR(d.A(0, 0), std::exp(-a * T), 1e-15);
  EXPECT_NEAR(d.B(0, 0), b * (1 - std::exp(-a * T)) / a, 1e-16);
}

TEST(Lti, DiscreteDoubleIntegratorFrfMatchesExactAndContinuousBelowTenthNyquist) {
  // Exact ZOH transfer function of 1/s^2: T^2/2 (z + 1)/(z - 1)^2. Against the continuous
  // response with the ZOH's half-sample delay e^{-j w T/2} removed, the ratio is
  // (theta/2)^2 cos(theta/2) / sin^2(theta/2) = 1 - theta^2/24 + O(theta^4), theta = w T, i.e. at
  // most 0.42 % at f_N/10 (theta = pi/10); we assert theta^2/20 (20 % above the leading term).
  const StateSpace s = double_integrator();
  const double T = 1e-4;
  const DiscreteStateSpace d = zoh_discretize(s, T);
  for (double f : {1.0, 10.0, 60.0, 200.0, 500.0}) {
    const double w = 2 * kPi * f, th = w * T;
    const cd z = std::exp(cd(0, th));
    const cd exact = T * T / 2 * (z + 1.0) / ((z - 1.0) * (z - 1.0));
    const cd Hd = frequency_response(d, w)(0, 0);
    EXPECT_LT(std::abs(Hd / exact - 1.0), 1e-9) << f;
    const cd Hc = frequency_response(s, w)(0, 0);
    EXPECT_NEAR(std::abs(Hc), 1.0 / (w * w), 1e-12 / (w * w));
    EXPECT_LT(std::abs(Hd / (Hc * std::exp(cd(0, -th / 2))) - 1.0), th * th / 20.0) << f;
  }
}

TEST(Lti, ContinuousFrfOfSecondOrderSystem) {
  // x'' + 2 zeta w0 x' + w0^2 x = k u: H = k / (w0^2 - w^2 + 2 j zeta w0 w).
  const double w0 = 2 * kPi * 50, zeta = 0.05, k = 7.0;
  StateSpace s{Eigen::MatrixXd(2, 2), Eigen::MatrixXd(2, 1), Eigen::MatrixXd(1, 2), Eigen::MatrixXd::Zero(1, 1)};
  s.A << 0, 1, -w0 * w0, -2 * zeta * w0;
  s.B << 0, k;
  s.C << 1, 0;
  for (double w : {1.0, 100.0, w0, 1000.0}) {
    const cd h = frequency_response(s, w)(0, 0);
    const cd e = k / cd(w0 * w0 - w * w, 2 * zeta * w0 * w);
    EXPECT_LT(std::abs(h - e), 1e-12 * std::abs(e));
  }
}

TEST(Lti, PolyrootsKnownPolynomial) {
  // (s + 1)(s + 20)(s^2 + 2 s + 5) s: roots -1, -20, -1 +- 2j, 0 (exact zero kept exact)
  std::vector<double> p = polymul(polymul({1, 1}, {1, 20}), polymul({1, 2, 5}, {1, 0}));
  auto r = polyroots(p);
  ASSERT_EQ(r.size(), 5u);
  std::vector<cd> expect{{0, 0}, {-1, 0}, {-20, 0}, {-1, 2}, {-1, -2}};
  for (const cd& e : expect) {
    double best = 1e300;
    for (const cd& x : r) best = std::min(best, std::abs(x - e));
    EXPECT_LT(best, 1e-10) << e;
  }
  int exact_zero = 0;
  for (const cd& x : r) exact_zero += (x == cd(0, 0));
  EXPECT_EQ(exact_zero, 1);
}

TEST(Lti, TustinBiquadIsSubstitutionAndExactAtPrewarp) {
  const double T = 1e-4, wn = 2 * kPi * 165.0;
  TransferFunction notch{{1, 2 * 0.015 * wn, wn * wn}, {1, 2 * 0.15 * wn, wn * wn}};
  const Biquad b = tustin_biquad(notch, T, wn);
  const double c = wn / std::tan(wn * T / 2);
  for (double f : {1.0, 50.0, 165.0, 700.0, 3000.0}) {
    const double w = 2 * kPi * f;
    const cd z = std::exp(cd(0, w * T));
    const cd s = c * (z - 1.0) / (z + 1.0);  // definition of the prewarped bilinear map
    EXPECT_LT(std::abs(b.frf(w, T) - notch.eval(s)), 1e-11) << f;
  }
  EXPECT_LT(std::abs(b.frf(wn, T) - notch.frf(wn)), 1e-12);  // prewarping: exact at wn
  EXPECT_NEAR(std::abs(b.frf(wn, T)), 0.1, 1e-12);            // depth zeta_z/zeta_p
}

TEST(Lti, TustinCascadeOfHighOrderTransferFunction) {
  // 4th-order num/den with a double integrator: factored and sectioned; compare the cascade's FRF
  // with the substitution s = c (z-1)/(z+1) into the unfactored polynomials.
  const double T = 1e-4, wp = 2 * kPi * 30;
  std::vector<double> num = polymul(polymul({1, 40}, {1, 300}), {1, 2 * 0.3 * 400, 400 * 400});
  std::vector<double> den = polymul(polymul({1, 0, 0}, {1, 75}), {1, 2000});
  TransferFunction tf{num, den};
  const SosCascade sos = tustin_prewarped(tf, T, wp);
  EXPECT_EQ(sos.sections.size(), 2u);
  const double c = wp / std::tan(wp * T / 2);
  for (double f : {0.5, 5.0, 30.0, 120.0, 900.0, 4000.0}) {
    const double w = 2 * kPi * f;
    const cd z = std::exp(cd(0, w * T));
    const cd e = tf.eval(c * (z - 1.0) / (z + 1.0));
    EXPECT_LT(std::abs(sos.frf(w) / e - 1.0), 1e-9) << f;
  }
  // the double integrator maps exactly to a double pole at z = 1: some section has 1 + a1 + a2 = 0
  int at_one = 0;
  for (const Biquad& b : sos.sections) at_one += (1.0 + b.a1 + b.a2 == 0.0);
  EXPECT_GE(at_one, 1);
}

TEST(Lti, SosFilterImpulseResponseMatchesDifferenceEquation) {
  // One section run by SosFilter (TDF-II) vs the direct-form-I difference equation in long double.
  const double T = 1e-4, w = 2 * kPi * 80;
  TransferFunction lp{{w * w}, {1, 2 * 0.4 * w, w * w}};
  SosCascade sos = tustin_prewarped(lp, T, w);
  sos.gain *= 2.5;
  SosFilter f(sos);
  const Biquad& b = sos.sections.at(0);
  long double x1 = 0, x2 = 0, y1 = 0, y2 = 0;
  for (int k = 0; k < 2000; ++k) {
    const double u = (k == 0) ? 1.0 : (k % 97 == 0 ? -0.5 : 0.0);
    const long double x = static_cast<long double>(sos.gain) * u;
    const long double y = b.b0 * x + b.b1 * x1 + b.b2 * x2 - b.a1 * y1 - b.a2 * y2;
    x2 = x1;
    x1 = x;
    y2 = y1;
    y1 = y;
    EXPECT_NEAR(f.step(u), static_cast<double>(y), 1e-12) << k;
  }
}

TEST(Lti, SosStateSpaceRealizationHasTheCascadeFrf) {
  const double T = 1e-4;
  TransferFunction tf{polymul({1, 100}, {1, 2 * 0.05 * 900, 900 * 900}), polymul({1, 0}, polymul({1, 2 * 0.5 * 500, 500 * 500}, {1, 3000}))};
  const SosCascade sos = tustin_prewarped(tf, T, 500);
  const DiscreteStateSpace ss = sos.state_space();
  for (double f : {1.0, 20.0, 143.0, 2000.0}) {
    const double w = 2 * kPi * f;
    EXPECT_LT(std::abs(frequency_response(ss, w)(0, 0) / sos.frf(w) - 1.0), 1e-10) << f;
  }
}

TEST(Lti, BalancedSpectralRadiusOfBadlyScaledMatrix) {
  // A = D R D^-1 with known eigenvalues 0.999 +- 0.01j, 0.5, 0.99995 and D spanning 1e-9 .. 1e9.
  Eigen::MatrixXd R = Eigen::MatrixXd::Zero(4, 4);
  R << 0.999, -0.01, 0.3, 0.0, 0.01, 0.999, 0.0, 0.2, 0, 0, 0.5, 0.7, 0, 0, 0, 0.99995;
  Eigen::VectorXd d(4);
  d << 1e-9, 1.0, 1e9, 1e4;
  const Eigen::MatrixXd A = d.asDiagonal() * R * d.cwiseInverse().asDiagonal();
  EXPECT_NEAR(spectral_radius(A), std::max(std::abs(cd(0.999, 0.01)), 0.99995), 1e-12);
}

TEST(Lti, InvalidArgumentsThrow) {
  StateSpace s{Eigen::MatrixXd::Zero(2, 2), Eigen::MatrixXd::Zero(3, 1), Eigen::MatrixXd::Zero(1, 2), Eigen::MatrixXd::Zero(1, 1)};
  EXPECT_THROW(zoh_discretize(s, 1e-3), std::invalid_argument);
  s.B = Eigen::MatrixXd::Zero(2, 1);
  EXPECT_THROW(zoh_discretize(s, 0.0), std::invalid_argument);
  EXPECT_THROW(zoh_discretize(s, std::nan("")), std::invalid_argument);
  TransferFunction improper{{1, 0, 0}, {1, 1}};
  EXPECT_THROW(tustin_prewarped(improper, 1e-4, 0.0), std::invalid_argument);
  TransferFunction ok{{1}, {1, 1}};
  EXPECT_THROW(tustin_prewarped(ok, 1e-4, kPi / 1e-4), std::invalid_argument);  // prewarp at Nyquist
}
