// Independent checks of the diagonal controller C (twin/controller) and of the MIMO loop.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <string>

#include "twin/controller.h"
#include "twin/margins.h"
#include "twin/peak_filter.h"
#include "twin/plant.h"
#include "twin/scenario.h"

using namespace scantwin;
using namespace scantwin::twin;
using cd = std::complex<double>;

namespace {
constexpr double kPi = 3.14159265358979323846;

// Least-squares fit of y[k] ~ a sin(w t) + b cos(w t) + c0 + c1 t + c2 t^2 over the samples
// (the polynomial absorbs the integrators' start-up drift); returns the complex gain a + j b
// relative to the input sin(w t), i.e. H = (a + j b) for input sin.
cd fit_sine(const std::vector<double>& y, double w, double T, std::size_t from) {
  const std::size_t n = y.size() - from;
  Eigen::MatrixXd A(n, 5);
  Eigen::VectorXd b(n);
  const double tm = (from + y.size()) * T / 2, ts = n * T;
  for (std::size_t k = 0; k < n; ++k) {
    const double t = (from + k) * T, tt = (t - tm) / ts;
    A.row(k) << std::sin(w * t), std::cos(w * t), 1.0, tt, tt * tt;
    b(k) = y[from + k];
  }
  const Eigen::VectorXd p = A.colPivHouseholderQr().solve(b);
  return {p(0), p(1)};  // y = Re((a + j b) e^{j w t} / j) = a sin + b cos  -> H = a + j b
}

Eigen::MatrixXd closed_loop_matrix(const DiscreteStateSpace& P, const DiscreteStateSpace& C) {
  // e = -y (regulation), u = C(e); P has D = 0.
  const Eigen::Index np = P.states(), nc = C.states();
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(np + nc, np + nc);
  A.topLeftCorner(np, np) = P.A - P.B * C.D * P.C;
  A.topRightCorner(np, nc) = P.B * C.C;
  A.bottomLeftCorner(nc, np) = -C.B * P.C;
  A.bottomRightCorner(nc, nc) = C.A;
  return A;
}
}  // namespace

TEST(Controller, NominalCrossoverIsAtBandwidth) {
  const ControllerParams c = default_controller_for(PlantParams::defaults());
  for (int l = 0; l < kNumAxes; ++l) {
    const auto& a = c.axis[l];
    const cd s(0, 2 * kPi * a.bandwidth_hz);
    const cd Pn = a.sensor_gain / (a.nominal_mass * s * s);
    EXPECT_NEAR(std::abs(Pn * axis_controller_frf(a, a.bandwidth_hz)), 1.0, 1e-9) << axis_name(l);
  }
}

TEST(Controller, DobReducesToTheEquivalentErrorFeedback) {
  // Evaluate the DOB structure directly with complex numbers: u = C_pid e + d_hat with
  // d_hat = Q (P_n^-1 e + u)  (y = -e), i.e. u = (C_pid + Q/P_n) e / (1 - Q); then lead, notch,
  // low-pass. C_pid = K (1 + w_i/s + (s/w_d)/(1 + s/w_df)) with w_c/w_d = derivative_ratio.
  ControllerParams c = default_controller_for(PlantParams::defaults());
  for (int variant = 0; variant < 2; ++variant) {
    if (variant == 1) {  // with the D term and the low-pass enabled
      c.axis[0].derivative_ratio = 0.3;
      c.axis[0].lowpass_hz = 600.0;
    }
    const AxisControllerParams& a = c.axis[0];
    const double K = axis_controller_gain(a);
    for (double f : {0.3, 2.0, 6.0, 30.0, 165.0, 700.0}) {
      const cd s(0, 2 * kPi * f);
      const double wc = 2 * kPi * a.bandwidth_hz, wi = a.integral_ratio * wc, wq = 2 * kPi * a.dob_cutoff_hz;
      const double wdf = a.derivative_filter_ratio * wc;
      const cd Cpid = K * (1.0 + wi / s + (a.derivative_ratio * s / wc) / (1.0 + s / wdf));
      const cd Q = wq * wq / (s * s + 2 * a.dob_damping * wq * s + wq * wq);
      const cd Pn = a.sensor_gain / (a.nominal_mass * s * s);
      // solve u = Cpid e + Q (e / Pn + u) for u/e
      const cd dob = (Cpid + Q / Pn) / (1.0 - Q);
      const double wz = 2 * kPi * a.lead_zero_hz, wp = 2 * kPi * a.lead_pole_hz, wn = 2 * kPi * a.notch_hz;
      const cd lead = (1.0 + s / wz) / (1.0 + s / wp);
      const cd notch = (s * s + 2 * a.notch_depth * a.notch_width * wn * s + wn * wn) /
                       (s * s + 2 * a.notch_width * wn * s + wn * wn);
      const double wl = 2 * kPi * a.lowpass_hz;
      const cd lpf =
          a.lowpass_hz > 0 ? wl * wl / (s * s + 2 * a.lowpass_damping * wl * s + wl * wl) : cd(1, 0);
      const cd expect = dob * lead * notch * lpf;
      EXPECT_LT(std::abs(axis_controller_frf(a, f) / expect - 1.0), 1e-10) << f << " variant " << variant;
    }
  }
}

TEST(Controller, DiscreteImplementationMatchesFrfBelowTenthNyquist) {
  // A sine through DiagonalController::step, amplitude/phase fitted after the transient.
  // (1) vs the realized cascade FRF (discrete_frf): must agree to the fit accuracy, 1e-6.
  // (2) vs the continuous C(jw): Tustin maps s -> c (z-1)/(z+1); prewarped per factor the residual
  // frequency warping is ~ ((w T)^2 - (w_p T)^2)/12 <= 0.8 % at f_N/10, times the factor's
  // log-slope; measured worst case 0.40 % (1 - 500 Hz, all axes). Asserted: 1 % up to 500 Hz.
  ControllerParams c0 = default_controller_for(PlantParams::defaults());
  ControllerParams c1 = c0;  // variant with the D term and the low-pass enabled on every axis
  for (auto& a : c1.axis) {
    a.derivative_ratio = 0.3;
    a.lowpass_hz = 600.0;
  }
  for (const ControllerParams& c : {c0, c1}) {
    const double T = c.sample_period_s;
    DiagonalController ctrl(c);
    for (double f : {3.0, 12.0, 30.0, 90.0, 165.0, 260.0, 500.0}) {
      ctrl.reset();
      const double w = 2 * kPi * f;
      const int n = static_cast<int>(std::max(2.0, 40.0 / f) / T);  // >= 2 s: DOB/PI transients settle
      std::vector<std::vector<double>> y(6);
      for (int k = 0; k < n; ++k) {
        Vec6 e = Vec6::Constant(std::sin(w * k * T));
        const Vec6 u = ctrl.step(e);
        for (int l = 0; l < 6; ++l) y[l].push_back(u(l));
      }
      const Vec6c Cd = ctrl.discrete_frf(f), Cc = ctrl.frf(f);
      for (int l = 0; l < 6; ++l) {
        const cd h = fit_sine(y[l], w, T, static_cast<std::size_t>(n / 2));
        EXPECT_LT(std::abs(h / Cd(l) - 1.0), 1e-6) << axis_name(l) << " " << f << " Hz";
        EXPECT_LT(std::abs(h / Cc(l) - 1.0), 0.01) << axis_name(l) << " " << f << " Hz";
      }
    }
  }
}

TEST(Controller, StateSpaceRealizationMatchesSos) {
  const ControllerParams c = default_controller_for(PlantParams::defaults());
  DiagonalController ctrl(c);
  const DiscreteStateSpace ss = ctrl.state_space();
  for (double f : {1.0, 30.0, 150.0}) {
    const Eigen::MatrixXcd H = frequency_response(ss, 2 * kPi * f);
    const Vec6c d = ctrl.discrete_frf(f);
    for (int l = 0; l < 6; ++l)
      for (int m = 0; m < 6; ++m)
        EXPECT_LT(std::abs(H(l, m) - (l == m ? d(l) : cd(0, 0))), 1e-9 * std::abs(d(l)));
  }
}

TEST(Controller, DefaultMarginsOnEveryAxis) {
  // SISO loops P_ll C_l without a peak filter on a dense grid 0.1 Hz .. 5 kHz.
  const StagePlant P(PlantParams::defaults());
  const ControllerParams c = default_controller_for(P.params());
  const auto f = log_frequency_grid_hz(0.1, 4999.0, 20000);
  const CircleCondition circ = circle_condition(MarginSpec{4.0, 20.0});  // paper section 4.2
  for (int l = 0; l < kNumAxes; ++l) {
    std::vector<cd> L;
    for (double fk : f) L.push_back(P.frf(fk)(l, l) * axis_controller_frf(c.axis[l], fk));
    const LoopMargins m = loop_margins(f, L);
    EXPECT_EQ(m.gain_crossovers_hz.size(), 1u) << axis_name(l);
    EXPECT_GE(m.gain_margin_db, 6.0) << axis_name(l);
    EXPECT_LE(m.lower_gain_margin_db, -6.0) << axis_name(l);  // conditionally stable (type 2 C)
    EXPECT_GE(m.phase_margin_deg, 30.0) << axis_name(l);
    EXPECT_GE(m.crossover_hz, 20.0) << axis_name(l);
    EXPECT_LE(m.crossover_hz, 40.0) << axis_name(l);
    EXPECT_GT(circle_distance(L, circ), 0.0) << axis_name(l);  // eq. (20) holds without filter
  }
}

TEST(Controller, DefaultLoopIsTunedCloseToThePaperDesignMargins) {
  // The paper's stage is tuned so that its design circle (g_m 4 dB, Phi_m 20 deg) holds without a
  // filter but not by much: a peak filter's phase lag below f_c then meets the circle (paper
  // Figs. 13-14). The default loop keeps PM 30..42 deg and GM 14..20 dB on every axis, and the
  // distance to the 4 dB / 20 deg circle stays below that of the earlier well-damped tuning
  // (DOB f_c/5, lead f_c/4 .. 4 f_c; scenarios/robust_controller.yaml) on x.
  const StagePlant P(PlantParams::defaults());
  const ControllerParams c = default_controller_for(P.params());
  const auto f = log_frequency_grid_hz(0.1, 4999.0, 20000);
  const CircleCondition circ = circle_condition(MarginSpec{4.0, 20.0});
  // The lead's maximum phase, closed form: asin((r - 1) / (r + 1)) with r = f_p / f_z = 6.25.
  const double r = c.axis[0].lead_pole_hz / c.axis[0].lead_zero_hz;
  EXPECT_NEAR(std::asin((r - 1) / (r + 1)) * 180 / kPi, 46.4, 0.1);
  for (int l = 0; l < kNumAxes; ++l) {
    std::vector<cd> L;
    for (double fk : f) L.push_back(P.frf(fk)(l, l) * axis_controller_frf(c.axis[l], fk));
    const LoopMargins m = loop_margins(f, L);
    EXPECT_LE(m.phase_margin_deg, 42.0) << axis_name(l);
    EXPECT_LE(m.gain_margin_db, 20.0) << axis_name(l);
    EXPECT_GE(m.gain_margin_db, 14.0) << axis_name(l);
  }
  AxisControllerParams robust = c.axis[0];
  robust.dob_cutoff_hz = 6.0;
  robust.lead_zero_hz = 7.5;
  robust.lead_pole_hz = 120.0;
  std::vector<cd> Lt, Lr;
  for (double fk : f) {
    Lt.push_back(P.frf(fk)(0, 0) * axis_controller_frf(c.axis[0], fk));
    Lr.push_back(P.frf(fk)(0, 0) * axis_controller_frf(robust, fk));
  }
  EXPECT_GE(loop_margins(f, Lr).phase_margin_deg, 51.0);
  // min |L + sigma| - r_m on x: 0.23 (this tuning) vs 0.37 (well-damped)
  EXPECT_LT(circle_distance(Lt, circ), 0.75 * circle_distance(Lr, circ));
}

TEST(Controller, MimoDiscreteClosedLoopIsStable) {
  // 6-DOF discrete plant with all couplings and the delay, diagonal discrete controller.
  const StagePlant P(PlantParams::defaults());
  const ControllerParams c = default_controller_for(P.params());
  DiagonalController ctrl(c);
  const DiscreteStateSpace Pd = P.discrete(c.sample_period_s);
  const Eigen::MatrixXd A = closed_loop_matrix(Pd, ctrl.state_space());
  const double r = spectral_radius(A);
  EXPECT_LT(r, 1.0);
  // Time-domain confirmation with the run-time controller (independent of the assembled matrix):
  // an initial velocity on every axis must decay (radius r -> factor r^n over n samples).
  Eigen::VectorXd x = Eigen::VectorXd::Zero(Pd.states());
  for (int l = 0; l < 6; ++l) x(2 * l + 1) = 1e-6;  // 1 um/s (1 urad/s)
  ctrl.reset();
  double early = 0.0, late = 0.0;
  const int n = 40000;  // 4 s
  for (int k = 0; k < n; ++k) {
    const Eigen::VectorXd y = Pd.C * x;
    const Vec6 u = ctrl.step(-Vec6(y));
    x = Pd.A * x + Pd.B * u;
    if (k < 2000) early = std::max(early, y.cwiseAbs().maxCoeff());
    if (k >= n - 2000) late = std::max(late, y.cwiseAbs().maxCoeff());
  }
  EXPECT_GT(early, 1.0);          // count: the initial velocity moves the stage
  EXPECT_LT(late, 1e-6 * early);  // and the loop brings it back
}

TEST(Controller, CouplingCanDestabilizeTheMimoLoop) {
  // The eigenvalue check can fail: a large sensor cross-talk makes the same controller unstable.
  PlantParams p = PlantParams::defaults();
  p.sensor_crosstalk(0, 5) = 1.2;  // x reads 1.2 count per count of ty ...
  p.sensor_crosstalk(5, 0) = 1.2;  // ... and ty 1.2 count per count of x
  const StagePlant P(p);
  const ControllerParams c = default_controller_for(PlantParams::defaults());
  DiagonalController ctrl(c);
  EXPECT_GT(spectral_radius(closed_loop_matrix(P.discrete(c.sample_period_s), ctrl.state_space())), 1.0);
}

TEST(Controller, ValidateNamesTheField) {
  ControllerParams c = default_controller_for(PlantParams::defaults());
  auto expect_field = [](ControllerParams cp, const std::string& field) {
    try {
      cp.validate();
      ADD_FAILURE() << "no exception for " << field;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  ControllerParams b = c;
  b.axis[0].notch_depth = 1.5;
  expect_field(b, "notch_depth");
  b = c;
  b.axis[3].dob_cutoff_hz = 40.0;  // above the 30 Hz bandwidth
  expect_field(b, "dob_cutoff_hz");
  b = c;
  b.axis[2].bandwidth_hz = 6000.0;  // above Nyquist
  expect_field(b, "bandwidth_hz");
  b = c;
  b.axis[1].lead_pole_hz = 1.0;  // below the lead zero
  expect_field(b, "lead_pole_hz");
  b = c;
  b.axis[5].nominal_mass = std::nan("");
  expect_field(b, "nominal_mass");
  b = c;
  b.sample_period_s = 0.0;
  expect_field(b, "sample_period_s");
  EXPECT_THROW(DiagonalController{b}, std::invalid_argument);
}

TEST(Controller, Fig18PathsOfTheDefaultStageInTheFrequencyDomain) {
  // The explanation of paper_x_axis's Fig. 18 pattern (twin/plant.h) in closed form on the model:
  // with the coarse-stage band force d b (b = band_coupling, per N along x), the measured error is
  // e = -(I + P C F)^-1 P b d, F = diag(F_x, 1, ..): the designed x filter (eq. 1, 6.54 Hz,
  // rho 0.72, eta 0.034). Premise: the default loop's S_x(6.5 - 7.5 Hz) is 0.08 - 0.25 at
  // -170 .. -110 deg. Then at the filter frequency tz falls (it reads the net x force's yaw) and
  // tx, ty rise (the terms that cancelled part of their own canceller torque vanish).
  const StagePlant P(PlantParams::defaults());
  const ControllerParams c = default_controller_for(P.params());
  const Vec6 b = Scenario::default_disturbances().gravity_canceller.band_coupling;
  const PeakFilter filt{2 * kPi * 6.54, 0.72, 0.034};
  const int X = 0, TZ = 2, TX = 4, TY = 5;
  for (double f : {6.54, 7.5}) {
    const Mat6c Pf = P.frf(f);
    Mat6c C = Mat6c::Zero();
    for (int l = 0; l < kNumAxes; ++l) C(l, l) = axis_controller_frf(c.axis[l], f);
    const cd Sx = 1.0 / (1.0 + Pf(X, X) * C(X, X));
    EXPECT_GT(std::abs(Sx), 0.08) << f;
    EXPECT_LT(std::abs(Sx), 0.25) << f;
    EXPECT_GT(std::arg(Sx) * 180 / kPi, -170.0) << f;
    EXPECT_LT(std::arg(Sx) * 180 / kPi, -110.0) << f;
    Mat6c CF = C;
    CF(X, X) *= peak_filter_frf(2 * kPi * f, filt);
    const Vec6c Pb = Pf * b.cast<cd>();
    const Vec6c e0 = (Mat6c::Identity() + Pf * C).partialPivLu().solve(Pb);
    const Vec6c e1 = (Mat6c::Identity() + Pf * CF).partialPivLu().solve(Pb);
    EXPECT_LT(std::abs(e1(X)), 0.35 * std::abs(e0(X))) << f;
    EXPECT_LT(std::abs(e1(TZ)), std::abs(e0(TZ))) << f;
    EXPECT_GT(std::abs(e1(TX)), std::abs(e0(TX))) << f;
    EXPECT_GT(std::abs(e1(TY)), std::abs(e0(TY))) << f;
  }
}
