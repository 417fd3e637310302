// The fixed diagonal feedback controller C of the paper (section 2.3, eq. 3): per axis a PID
// controller, a disturbance observer (DOB), a phase-lead filter, a notch at the axis' flexible
// mode and a second-order low-pass. Input: tracking error e_l in count; output: force N (x, y, z)
// or torque N m (tz, tx, ty).
//
// Per axis, with the nominal rigid-body model P_n(s) = k_s / (m_n s^2) (count per N):
//   C_pid(s) = K (1 + w_i / s + (s / w_d) / (1 + s / w_df))
//   Q(s)     = w_q^2 / (s^2 + 2 zeta_q w_q s + w_q^2)            (DOB low-pass, relative degree 2)
//   DOB acting on the error signal (regulation, y = -e): d_hat = Q (P_n^-1 y - u) and
//   u = C_pid e - d_hat give u (1 - Q) = (C_pid + Q P_n^-1) e, so the equivalent error-to-force
//   controller is C_dob = (C_pid + Q P_n^-1) / (1 - Q). 1 - Q = s (s + 2 zeta_q w_q) / (...),
//   so the DOB adds an integrator (type-2 controller, as in the paper's Fig. 8).
//   Lead(s)  = (1 + s / w_z) / (1 + s / w_p)
//   Notch(s) = (s^2 + 2 zeta_z w_n s + w_n^2) / (s^2 + 2 zeta_p w_n s + w_n^2), depth zeta_z/zeta_p
//   LPF(s)   = w_lp^2 / (s^2 + 2 zeta_lp w_lp s + w_lp^2)
//   C_l(s)   = C_dob(s) Lead(s) Notch(s) LPF(s)
// K is set so that |P_n(j w_c) C_l(j w_c)| = 1 at the target crossover w_c = 2 pi bandwidth_hz.
//
// Discrete implementation: each factor is Tustin-transformed with prewarping at its own relevant
// frequency (C_dob at w_c, lead at sqrt(w_z w_p), notch at w_n, LPF at w_lp) and run as a cascade
// of second-order sections (transposed direct form II).
#pragma once

#include <array>
#include <vector>

#include "twin/frequency_response.h"
#include "twin/lti.h"
#include "twin/plant.h"

namespace scantwin::twin {

struct AxisControllerParams {
  double bandwidth_hz = 30.0;         // target gain crossover f_c of P_n C, Hz
  double nominal_mass = 700.0;        // m_n, kg (x, y, z) or J_n, kg m^2 (tz, tx, ty)
  double sensor_gain = 1e9;           // k_s, count per m (or per rad) of the nominal model
  double integral_ratio = 0.125;      // w_i / w_c (PID integral corner)
  double derivative_ratio = 0.0;      // w_c / w_d: D gain relative to P at w_c (0 = no D term)
  double derivative_filter_ratio = 8.0;   // w_df / w_c (D-term roll-off)
  double dob_cutoff_hz = 8.0;         // Q cutoff f_q, Hz (0 = no DOB)
  double dob_damping = 1.0;           // zeta_q
  double lead_zero_hz = 12.0;         // f_z, Hz (0 = no lead)
  double lead_pole_hz = 75.0;         // f_p, Hz
  double notch_hz = 0.0;              // f_n, Hz (0 = no notch)
  double notch_depth = 0.1;           // zeta_z / zeta_p: gain at f_n (0.1 = -20 dB)
  double notch_width = 0.3;           // zeta_p (denominator damping: the notch's width)
  double lowpass_hz = 0.0;            // f_lp, Hz (0 = no low-pass)
  double lowpass_damping = 0.7;       // zeta_lp
  void validate(double Ts_s) const;   // throws std::invalid_argument naming the field
};

struct ControllerParams {
  std::array<AxisControllerParams, kNumAxes> axis{};
  double sample_period_s = 1e-4;      // servo period Ts, s (10 kHz)
  void validate() const;
};

// Defaults derived from the plant: nominal mass/inertia and sensor gain of each axis, crossover
// 30 Hz on every axis (the paper/oracle's f_c on x), notch at the axis' dominant flexible mode,
// PI with the lead as derivative action (f_i = f_c/8, derivative_ratio 0), DOB f_q = 0.27 f_c, lead
// f_c/2.5 .. 2.5 f_c, notch -20 dB, no LPF: tuned like the paper's stage, close to its design
// margins (g_m 4 dB, Phi_m 20 deg). On PlantParams::defaults(): GM 15-19 dB, PM 33-40 deg on every
// axis (see tests/twin/test_controller.cpp); scenarios/robust_controller.yaml keeps the earlier
// well-damped tuning (DOB f_c/5, lead f_c/4 .. 4 f_c: GM >= 21 dB, PM >= 51 deg).
ControllerParams default_controller_for(const PlantParams& plant);

// One factor of C_l with the frequency at which its Tustin transform is prewarped (rad/s).
struct ControllerFactor {
  const char* name = "";
  TransferFunction tf;
  double prewarp_rad_s = 0.0;
};
// The factors of C_l, product = C_l(s) (the loop gain K is inside the "pid_dob" factor).
std::vector<ControllerFactor> axis_controller_factors(const AxisControllerParams& a);
// Loop gain K (N per count) that puts the nominal crossover at bandwidth_hz.
double axis_controller_gain(const AxisControllerParams& a);
// Continuous C_l(j 2 pi f), N per count (or N m per count).
cdouble axis_controller_frf(const AxisControllerParams& a, double f_hz);
// The discrete SOS cascade of C_l (Tustin, prewarped per factor).
SosCascade axis_controller_sos(const AxisControllerParams& a, double Ts_s);

// Continuous FRF of the diagonal C on a grid (paper eq. 3; the data designer/controller.csv use).
ControllerFrf controller_frf(const ControllerParams& c, const std::vector<double>& f_hz);

// The discrete diagonal controller (one SOS cascade per axis).
class DiagonalController {
 public:
  explicit DiagonalController(const ControllerParams& c);  // validates
  // One servo sample: error (count) -> force/torque (N, N m).
  Vec6 step(const Vec6& error_count);
  void reset();

  const ControllerParams& params() const { return c_; }
  double sample_period_s() const { return c_.sample_period_s; }
  Vec6c frf(double f_hz) const;                               // continuous C(j w)
  ControllerFrf frf(const std::vector<double>& f_hz) const;   // continuous, on a grid
  Vec6c discrete_frf(double f_hz) const;                      // realized C(e^{j w Ts})
  const SosCascade& sos(int axis) const { return filters_.at(axis).cascade(); }
  // Block-diagonal discrete state space of all six axes (for the dense "floor" model).
  DiscreteStateSpace state_space() const;

 private:
  ControllerParams c_;
  std::array<SosFilter, kNumAxes> filters_;  // coefficients (cascade()); step() runs the copy below
  // The six cascades interleaved for step(): section k of all axes side by side (axis-minor), so
  // the six TDF-II updates of one section are independent (SIMD over the axes). Axes with fewer
  // sections are padded with identity sections (b0 = 1). Per section 5 x 6 coefficients
  // (b0, b1, b2, a1, a2) and 2 x 6 states (s1, s2). Same arithmetic per axis as SosFilter::step.
  using Axes = Eigen::Array<double, kNumAxes, 1>;
  struct Section {
    Axes b0, b1, b2, a1, a2;
  };
  struct SectionState {
    Axes s1, s2;
  };
  Axes gain_ = Axes::Ones();
  std::vector<Section> sec_;
  std::vector<SectionState> state_;
};

}  // namespace scantwin::twin
