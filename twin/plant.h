// Physical 6-DOF model of a large FPD fine stage floating on air bearings (paper section 2.1):
// axes (x, y, tz, z, tx, ty), inputs (f_x, f_y, tau_z, f_z, tau_x, tau_y) in N / N m, outputs in
// sensor count (x, y, z: 1 count = 1 nm; tz, tx, ty: 1 count = 1 nrad).
//
//   P(s) = e^{-s tau} S_c K_s [ Cg (M s^2)^-1 Bg + sum_i g_i phi_out,i phi_in,i^T / (s^2 + 2 zeta_i w_i s + w_i^2) ]
//
// M  = diag(m_x, m_y, J_z, m_z, J_x, J_y)  (kg, kg m^2): rigid body at the centre of gravity (CoG)
// Bg = input_coupling_matrix(): generalized force/torque at the CoG per unit axis input; a net
//      force applied at an offset r from the CoG also produces the torque r x F.
// Cg = output_geometry_matrix(): small-angle displacement at the measurement point (point of
//      control) at offset r_s from the CoG: d = t + theta x r_s.
// K_s = diag(count/m, count/m, count/rad, count/m, count/rad, count/rad).
// S_c = sensor cross-talk, count per count (near identity; mounting misalignment, beam-angle and
//      baseline gain errors of the laser interferometers/encoders).
// Flexible modes: modal gain g_i (1/kg for a translational primary axis, 1/(kg m^2) rotational),
//      phi_in (modal participation of each axis input, dimensionless), phi_out (m or rad at the
//      sensor per unit modal displacement of the primary axis, dimensionless); each mode mainly
//      on one axis with small components on the others, so modes couple the axes a little.
// tau = actuator (amplifier/current loop) + computation delay, s.
#pragma once

#include <Eigen/Dense>
#include <vector>

#include "twin/frequency_response.h"
#include "twin/lti.h"

namespace scantwin::twin {

struct FlexibleMode {
  double freq_hz = 150.0;   // undamped natural frequency, Hz
  double damping = 0.02;    // damping ratio zeta, >= 0 (lightly damped: 0.005 - 0.05)
  double modal_gain = 0.0;  // g_i, 1/kg (or 1/(kg m^2)); compare with 1/m of the primary axis
  Vec6 shape_in = Vec6::Zero();   // phi_in, per axis input
  Vec6 shape_out = Vec6::Zero();  // phi_out, per axis output (m or rad per modal unit)
};

struct PlantParams {
  // Rigid body (paper: "second-order rigid body system in each axis" below ~10 Hz).
  double mass_x_kg = 700.0;   // fine stage + the x linear-motor carriage that moves with it
  double mass_y_kg = 500.0;   // fine stage (y carriage is decoupled by its own guide)
  double mass_z_kg = 500.0;   // fine stage on the air bearings / gravity canceller
  double inertia_tz_kgm2 = 350.0;  // about z (2 m x 2 m plate class: m (a^2 + b^2)/12)
  double inertia_tx_kgm2 = 180.0;  // about x
  double inertia_ty_kgm2 = 220.0;  // about y

  // Actuation geometry: point on the line of action of the net f_x, f_y, f_z (m, relative to the
  // CoG, components x, y, z). Nominally zero (thrust distribution through the CoG).
  Eigen::Vector3d fx_point_m{0.0, 0.012, 0.020};
  Eigen::Vector3d fy_point_m{-0.010, 0.0, 0.015};
  Eigen::Vector3d fz_point_m{0.008, -0.010, 0.0};
  // Measurement point (point of control, where x, y, z are measured), m relative to the CoG.
  Eigen::Vector3d sensor_point_m{0.005, -0.004, 0.030};

  // Sensor cross-talk S_c (count per count), near identity; see default_sensor_crosstalk().
  Mat6 sensor_crosstalk = Mat6::Identity();

  std::vector<FlexibleMode> modes;  // at least one per axis by default (30 - 300 Hz)

  double delay_s = 250e-6;               // actuator + computation delay tau, s
  double sensor_count_per_m = 1e9;       // 1 count = 1 nm
  double sensor_count_per_rad = 1e9;     // 1 count = 1 nrad
  double control_sample_period_s = 1e-4; // servo period (10 kHz); modes must lie below its Nyquist

  // The full default stage: the values above, default_sensor_crosstalk() and
  // default_flexible_modes(). NOTE: a plain PlantParams{} is the bare rigid body (identity
  // cross-talk, no flexible modes); use defaults() for the twin's stage.
  static PlantParams defaults();
  // Throws std::invalid_argument naming the field (mass <= 0, damping < 0, mode frequency outside
  // (0, Nyquist of control_sample_period_s), delay < 0, sensor gain <= 0, non-finite ...).
  void validate() const;
  Vec6 rigid_body_mass() const;  // (m_x, m_y, J_z, m_z, J_x, J_y)
  Vec6 sensor_gain() const;      // K_s diagonal: count/m or count/rad per axis
};

// 0.5 - 1.5 % off-diagonals; column x (y -1.0 %, tz +1.0 %, z -1.2 %, tx +1.0 %) is how the y,
// tz, z and tx sensors read the x error motion (plant.cpp names each origin). Together with f_x's
// offset from the CoG (fx_point_m: T_z = -a_y f_x, T_y = a_z f_x) these are the cross-axis paths of
// the paper's Fig. 18 discussion. On the default loop S_x(6.5 - 7.5 Hz) is 0.12 - 0.17 at about
// -140 deg: the net x force (u + d, the x error motion) is nearly in anti-phase with the
// disturbance. A peak filter drives it to ~0 near its frequency, so a path that reads the x motion
// falls (tz -5 %: the yaw of the net x force at a_y), and a path whose term partly cancelled an
// axis' own canceller torque (same coarse-stage source) rises: ty +8 % (a_z S_x d against the
// canceller's c_ty d), tx +1 % (the tx sensor's +1 % of x against c_tx d).
// Why y and z move by only ~0.3 % (scenarios/paper_x_axis.yaml, measured with one disturbance
// realization): their errors (15.7 and 24.1 count RMS against x 45) are their own coarse-stage and
// ground forces; the x path alone puts 0.11 count RMS into y. A 2 % drop would need y <- x -8 % and
// z <- x -10 % (8-10x what interferometer/encoder alignment gives, and 2 orders above a calibrated
// stage); with 1 % cross-talk it would need y and z own errors of ~2-3 count (y's and z's own
// disturbances 5-8x lower). Neither is this stage, so the twin does not claim that part of Fig. 18.
Mat6 default_sensor_crosstalk();
std::vector<FlexibleMode> default_flexible_modes(const PlantParams& rigid);  // one per axis

// Bg: column j = generalized force (F_x, F_y, T_z, F_z, T_x, T_y) at the CoG produced by a unit
// axis input j (N or N m). Forces at an offset r produce T = r x F; torques pass unchanged.
Mat6 input_coupling_matrix(const PlantParams& p);
// Cg: displacement (x, y, tz, z, tx, ty) at the measurement point per unit CoG coordinate.
Mat6 output_geometry_matrix(const PlantParams& p);

class StagePlant {
 public:
  explicit StagePlant(PlantParams p = PlantParams::defaults());  // validates
  const PlantParams& params() const { return p_; }

  // EXACT continuous FRF P(j w), including e^{-j w tau}; count per N (N m). f_hz > 0.
  Mat6c frf(double f_hz) const;
  PlantFrf frf(const std::vector<double>& f_hz) const;

  // Continuous state space WITHOUT the delay. States: for each axis (q_l in m/rad, q_l' in m/s or
  // rad/s), then per mode (eta_i, eta_i'/w_i) (balanced scaling). Output in count.
  const StateSpace& continuous() const { return ss_; }

  // Exact ZOH discretization of e^{-s tau} P0(s): tau = l Ts + tau_f (0 <= tau_f < Ts). The input
  // held over [k Ts, (k+1) Ts) is delayed by tau, so x[k+1] = Phi x + G1 u[k-l-1] + G0 u[k-l]
  // (modified z-transform split, G0 = Gamma(Ts - tau_f), G1 = Phi(Ts - tau_f) Gamma(tau_f)). The
  // buffered past inputs are appended as states (6 per sample of delay; the newest first). D = 0.
  DiscreteStateSpace discrete(double Ts_s) const;
  // Number of input-buffer samples used by discrete(Ts_s): l + 1 if tau_f > 0, else l.
  int delay_buffer_samples(double Ts_s) const;

 private:
  PlantParams p_;
  StateSpace ss_;
};

}  // namespace scantwin::twin
