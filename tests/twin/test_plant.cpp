// Independent checks of the 6-DOF stage model (twin/plant).
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <string>

#include "twin/plant.h"

using namespace scantwin;
using namespace scantwin::twin;
using cd = std::complex<double>;

namespace {
constexpr double kPi = 3.14159265358979323846;

PlantParams decoupled_single_mode() {
  PlantParams p;  // geometry offsets zeroed, identity cross-talk, one mode on x only
  p.fx_point_m.setZero();
  p.fy_point_m.setZero();
  p.fz_point_m.setZero();
  p.sensor_point_m.setZero();
  p.sensor_crosstalk.setIdentity();
  FlexibleMode m;
  m.freq_hz = 150.0;
  m.damping = 0.02;
  m.modal_gain = 0.3 / p.mass_x_kg;
  m.shape_in(0) = 1.0;
  m.shape_out(0) = 1.0;
  p.modes = {m};
  p.delay_s = 300e-6;
  return p;
}

void expect_throws_naming(const PlantParams& p, const std::string& field) {
  try {
    p.validate();
    ADD_FAILURE() << "no exception for " << field;
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
  }
}
}  // namespace

TEST(Plant, SingleAxisFrfMatchesHandClosedForm) {
  const PlantParams p = decoupled_single_mode();
  const StagePlant P(p);
  for (double f : {1.0, 6.5, 30.0, 149.0, 150.0, 151.0, 400.0}) {
    const double w = 2 * kPi * f, wi = 2 * kPi * 150.0;
    const cd s(0, w);
    const cd expect = std::exp(-s * 300e-6) * 1e9 *
                      (1.0 / (700.0 * s * s) + (0.3 / 700.0) / (s * s + 2 * 0.02 * wi * s + wi * wi));
    const Mat6c H = P.frf(f);
    EXPECT_LT(std::abs(H(0, 0) - expect), 1e-12 * std::abs(expect)) << f;
    // y axis: rigid body only, 500 kg
    EXPECT_LT(std::abs(H(1, 1) - std::exp(-s * 300e-6) * 1e9 / (500.0 * s * s)), 1e-12 * std::abs(H(1, 1)));
    for (int i = 0; i < 6; ++i)
      for (int j = 0; j < 6; ++j)
        if (i != j) {
          EXPECT_EQ(std::abs(H(i, j)), 0.0) << i << "," << j;
        }
  }
}

TEST(Plant, ForceAtOffsetProducesExpectedTorque) {
  PlantParams p;
  p.fx_point_m = {0.0, 0.0, 0.05};  // f_x applied 5 cm above the CoG
  p.fy_point_m.setZero();
  p.fz_point_m = {0.1, 0.0, 0.0};   // f_z applied 10 cm ahead (+x) of the CoG
  const Mat6 B = input_coupling_matrix(p);
  const int X = 0, Y = 1, TZ = 2, Z = 3, TX = 4, TY = 5;
  // By hand: r = (0,0,h), F = (f,0,0) -> r x F = (0, h f, 0): +tau_y = 0.05 N m per N.
  EXPECT_DOUBLE_EQ(B(TY, X), 0.05);
  EXPECT_DOUBLE_EQ(B(TX, X), 0.0);
  EXPECT_DOUBLE_EQ(B(TZ, X), 0.0);
  // r = (a,0,0), F = (0,0,f) -> r x F = (0, -a f, 0): tau_y = -0.1 N m per N.
  EXPECT_DOUBLE_EQ(B(TY, Z), -0.1);
  EXPECT_DOUBLE_EQ(B(TX, Z), 0.0);
  // general offsets against Eigen's cross product
  p.fx_point_m = {0.011, -0.023, 0.037};
  p.fy_point_m = {-0.019, 0.007, 0.029};
  p.fz_point_m = {0.013, -0.017, 0.003};
  const Mat6 G = input_coupling_matrix(p);
  const Eigen::Vector3d r[3] = {p.fx_point_m, p.fy_point_m, p.fz_point_m};
  const int col[3] = {X, Y, Z};
  for (int k = 0; k < 3; ++k) {
    Eigen::Vector3d F = Eigen::Vector3d::Zero();
    F(k) = 1.0;
    const Eigen::Vector3d T = r[k].cross(F);  // (T_x, T_y, T_z)
    EXPECT_NEAR(G(TX, col[k]), T.x(), 1e-15);
    EXPECT_NEAR(G(TY, col[k]), T.y(), 1e-15);
    EXPECT_NEAR(G(TZ, col[k]), T.z(), 1e-15);
    for (int t = 0; t < 3; ++t) EXPECT_DOUBLE_EQ(G(col[t], col[k]), t == k ? 1.0 : 0.0);
  }
  // torques are couples: unaffected by the offsets
  for (int j : {TZ, TX, TY})
    for (int i = 0; i < 6; ++i) EXPECT_DOUBLE_EQ(G(i, j), i == j ? 1.0 : 0.0);
  // the rigid-body low-frequency response shows it: P_ty,x / P_ty,ty = 0.037 (count per count,
  // same sensor gain, no cross-talk, no sensor offset)
  p.sensor_point_m.setZero();
  p.sensor_crosstalk.setIdentity();
  p.modes.clear();
  const Mat6c H = StagePlant(p).frf(0.5);
  EXPECT_NEAR((H(TY, X) / H(TY, TY)).real(), 0.037, 1e-12);
}

TEST(Plant, SensorPointGeometryMatchesCrossProduct) {
  PlantParams p;
  p.sensor_point_m = {0.21, -0.13, 0.08};
  const Mat6 C = output_geometry_matrix(p);
  const Eigen::Vector3d th(3e-6, -2e-6, 5e-6);  // (tx, ty, tz) rad
  const Eigen::Vector3d t(1e-6, 2e-6, -4e-6);   // (x, y, z) m
  Vec6 q;
  q << t.x(), t.y(), th.z(), t.z(), th.x(), th.y();
  const Vec6 y = C * q;
  const Eigen::Vector3d d = t + th.cross(p.sensor_point_m);  // small-angle displacement at the point
  EXPECT_NEAR(y(0), d.x(), 1e-20);
  EXPECT_NEAR(y(1), d.y(), 1e-20);
  EXPECT_NEAR(y(3), d.z(), 1e-20);
  EXPECT_EQ(y(2), th.z());
  EXPECT_EQ(y(4), th.x());
  EXPECT_EQ(y(5), th.y());
}

TEST(Plant, StateSpaceFrfEqualsModalFrf) {
  // Two independent computations: the modal sum of frf() and an LU solve on continuous().
  const StagePlant P(PlantParams::defaults());
  for (double f : {0.7, 5.0, 33.0, 120.0, 141.0, 165.0, 245.0, 480.0}) {
    const double w = 2 * kPi * f;
    const Eigen::MatrixXcd H = frequency_response(P.continuous(), w) * std::exp(cd(0, -w * P.params().delay_s));
    const Mat6c M = P.frf(f);
    EXPECT_LT((H - M).norm(), 1e-10 * M.norm()) << f;
  }
}

TEST(Plant, DiscreteFrfMatchesContinuousBelowTenthNyquist) {
  // ZOH: P_d(e^{jwT}) = P(jw) e^{-jwT/2} (1 + O((wT)^2)); for 1/s^2 the deviation is <= theta^2/24
  // = 0.41 % at f_N/10 (see test_lti); near the lightly damped modes the ZOH's sinc weighting of
  // the residue is of the same order. Asserted: 1 % of ||P||_F up to f_N/10 = 500 Hz at 10 kHz.
  const StagePlant P(PlantParams::defaults());
  const double T = 1e-4;
  const DiscreteStateSpace d = P.discrete(T);
  EXPECT_EQ(P.delay_buffer_samples(T), 3);  // 250 us = 2.5 samples
  EXPECT_EQ(d.states(), P.continuous().states() + 18);
  for (double f : {1.0, 6.5, 30.0, 100.0, 120.0, 140.0, 165.0, 190.0, 210.0, 245.0, 350.0, 500.0}) {
    const double w = 2 * kPi * f;
    const Mat6c Pc = P.frf(f) * std::exp(cd(0, -w * T / 2));
    const Eigen::MatrixXcd Pd = frequency_response(d, w);
    EXPECT_LT((Pd - Pc).norm(), 0.01 * Pc.norm()) << f;
  }
}

TEST(Plant, DiscreteStepResponseWithFractionalDelayIsExactAtSamples) {
  // Rigid x only (no modes, no coupling): a unit force step at t = 0 delayed by tau gives
  // y(t) = k_s (t - tau)^2 / (2 m) for t > tau: ZOH discretization must reproduce it exactly at
  // every sample, for integer and fractional delays.
  for (double tau : {0.0, 1e-4, 2.5e-4, 3.3e-4, 0.37e-4}) {
    PlantParams p = decoupled_single_mode();
    p.modes.clear();
    p.delay_s = tau;
    const StagePlant P(p);
    const double T = 1e-4;
    const DiscreteStateSpace d = P.discrete(T);
    Eigen::VectorXd x = Eigen::VectorXd::Zero(d.states());
    Eigen::VectorXd u = Eigen::VectorXd::Zero(6);
    u(0) = 1.0;
    for (int k = 0; k <= 60; ++k) {
      const double t = k * T;
      const double expect = t > tau ? 1e9 * (t - tau) * (t - tau) / (2 * 700.0) : 0.0;
      const double y = (d.C * x)(0);
      EXPECT_NEAR(y, expect, 1e-9 * std::max(1.0, expect)) << "tau " << tau << " k " << k;
      x = d.A * x + d.B * u;
    }
  }
}

TEST(Plant, DefaultsArePhysicalAndCoupled) {
  const PlantParams p = PlantParams::defaults();
  EXPECT_NO_THROW(p.validate());
  ASSERT_GE(p.modes.size(), 6u);
  bool axis_has_mode[6] = {};
  for (const auto& m : p.modes) {
    EXPECT_GE(m.freq_hz, 30.0);
    EXPECT_LE(m.freq_hz, 300.0);
    EXPECT_GT(m.damping, 0.0);
    EXPECT_LT(m.damping, 0.05);
    int i;
    m.shape_in.cwiseAbs().maxCoeff(&i);
    axis_has_mode[i] = true;
  }
  for (bool b : axis_has_mode) EXPECT_TRUE(b);
  for (int i = 0; i < 6; ++i) {
    EXPECT_EQ(p.sensor_crosstalk(i, i), 1.0);
    for (int j = 0; j < 6; ++j)
      if (i != j) EXPECT_LE(std::abs(p.sensor_crosstalk(i, j)), 0.02);
  }
  // off-diagonal terms exist but are small (column-normalized, as in eq. 16), below 10 Hz
  const Mat6c H = StagePlant(p).frf(2.0);
  double max_rel = 0.0;
  for (int j = 0; j < 6; ++j)
    for (int i = 0; i < 6; ++i)
      if (i != j) max_rel = std::max(max_rel, std::abs(H(i, j) / H(j, j)));
  EXPECT_GT(max_rel, 0.005);
  EXPECT_LT(max_rel, 0.1);
}

TEST(Plant, XErrorReachesZByTheHandComputedPaths) {
  // Below the modes, P = S_c K_s Cg (M s^2)^-1 Bg: an x force f gives x = f / m_x and, through its
  // z offset a_z, theta_y = a_z f / J_y. The z sensor reads z + tx r_y - ty r_x (sensor point r)
  // and then S_c adds S_c(z, x) x + S_c(z, ty) ty (all in count, 1 count = 1 nm = 1 nrad), so
  // P_zx / P_xx = S_c(z, x) + (a_z m_x / J_y) (S_c(z, ty) - r_x) + the S_c(x, .) terms of P_xx.
  const PlantParams p = PlantParams::defaults();
  const Mat6c H = StagePlant(p).frf(1.0);
  const int X = 0, Z = 3, TY = 5;
  const double ty_per_x = p.fx_point_m.z() * p.mass_x_kg / p.inertia_ty_kgm2;
  const double z_per_x = p.sensor_crosstalk(Z, X) + ty_per_x * (p.sensor_crosstalk(Z, TY) - p.sensor_point_m.x());
  const double x_per_x = 1.0 + ty_per_x * p.sensor_point_m.z() + p.sensor_crosstalk(X, TY) * ty_per_x;
  EXPECT_NEAR((H(Z, X) / H(X, X)).real(), z_per_x / x_per_x, 2e-4);
  EXPECT_NEAR(p.sensor_crosstalk(Z, X), -0.012, 1e-15);  // the 45 deg z mirror's residual (plant.cpp)
}

TEST(Plant, XErrorReachesTxByTheHandComputedPaths) {
  // tx is the difference of the two 45 deg z sensors over their 1 m baseline; their x residuals
  // differ by 1 % (plant.cpp), so S_c(tx, x) = +0.01. Below the modes an x force f gives
  // x = f / m_x, theta_y = a_z f / J_y, theta_z = -a_y f / J_z (fx_point a); at the sensor point r:
  // x_s = x + ty r_z - tz r_y, y_s = tz r_x, z_s = -ty r_x. The tx reading adds
  // S_c(tx, x) x_s + S_c(tx, y) y_s + S_c(tx, z) z_s + S_c(tx, ty) ty, the x reading
  // x_s + S_c(x, y) y_s + S_c(x, tz) tz.
  const PlantParams p = PlantParams::defaults();
  const Mat6c H = StagePlant(p).frf(1.0);
  const int X = 0, Y = 1, TZ = 2, Z = 3, TX = 4, TY = 5;
  const Eigen::Vector3d& a = p.fx_point_m;
  const Eigen::Vector3d& r = p.sensor_point_m;
  const double ty = a.z() * p.mass_x_kg / p.inertia_ty_kgm2;  // per unit x (count/count)
  const double tz = -a.y() * p.mass_x_kg / p.inertia_tz_kgm2;
  const double xs = 1.0 + ty * r.z() - tz * r.y(), ys = tz * r.x(), zs = -ty * r.x();
  const auto& S = p.sensor_crosstalk;
  const double tx_read = S(TX, X) * xs + S(TX, Y) * ys + S(TX, Z) * zs + S(TX, TY) * ty;
  const double x_read = xs + S(X, Y) * ys + S(X, TZ) * tz;
  EXPECT_NEAR((H(TX, X) / H(X, X)).real(), tx_read / x_read, 2e-4);
  EXPECT_NEAR(S(TX, X), 0.010, 1e-15);
  // the two z sensors' residuals: mean S_c(z, x), difference S_c(tx, x) x 1 m: -0.7 % and -1.7 %
  EXPECT_NEAR(S(Z, X) + 0.5 * S(TX, X), -0.007, 1e-12);
  EXPECT_NEAR(S(Z, X) - 0.5 * S(TX, X), -0.017, 1e-12);
}

TEST(Plant, ValidateNamesTheField) {
  PlantParams p = PlantParams::defaults();
  p.mass_x_kg = 0.0;
  expect_throws_naming(p, "mass_x_kg");
  p = PlantParams::defaults();
  p.inertia_tx_kgm2 = -3.0;
  expect_throws_naming(p, "inertia_tx_kgm2");
  p = PlantParams::defaults();
  p.modes[2].damping = -0.01;
  expect_throws_naming(p, "modes[2].damping");
  p = PlantParams::defaults();
  p.modes[0].freq_hz = 5000.0;  // = Nyquist of 10 kHz
  expect_throws_naming(p, "modes[0].freq_hz");
  p = PlantParams::defaults();
  p.delay_s = std::nan("");
  expect_throws_naming(p, "delay_s");
  p = PlantParams::defaults();
  p.sensor_count_per_rad = 0.0;
  expect_throws_naming(p, "sensor_count_per_rad");
  p = PlantParams::defaults();
  p.fy_point_m.x() = INFINITY;
  expect_throws_naming(p, "fy_point_m");
  p = PlantParams::defaults();
  EXPECT_THROW(StagePlant(p).discrete(1e-2), std::invalid_argument);  // modes above 50 Hz Nyquist
  EXPECT_THROW(StagePlant(p).frf(-1.0), std::invalid_argument);
}
