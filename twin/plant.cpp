#include "twin/plant.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace scantwin::twin {

namespace {

constexpr double kPi = 3.14159265358979323846;

void require(bool ok, const std::string& field, const std::string& what) {
  if (!ok) throw std::invalid_argument("PlantParams." + field + ": " + what);
}

bool finite3(const Eigen::Vector3d& v) { return v.allFinite(); }

Vec6 unit(int i) {
  Vec6 e = Vec6::Zero();
  e(i) = 1.0;
  return e;
}

}  // namespace

Mat6 default_sensor_crosstalk() {
  // count per count. Translational pairs: interferometer/encoder mounting misalignment of
  // 0.5 - 1 % (a beam tilted by 8 mrad reads 0.8 % of the orthogonal motion). Rotation rows: the
  // angle is a difference of two sensors over a ~1 m baseline, so a 1 % gain mismatch of one of
  // them reads 1 % of the translation as angle (nm -> nrad over 1 m). Rotation <-> rotation:
  // beam-angle cross-talk 0.5 - 1 %.
  // The x error motion in the y, tz and z readings (the first cross-axis path of the paper's
  // Fig. 18 discussion, "the interaction of the disturbance from the x-axis"):
  //  - y <- x -1.0 %: the y encoder head/interferometer beam is tilted by ~10 mrad in the xy plane
  //    (mounting tolerance plus the residual non-orthogonality of the x and y mirrors after
  //    calibration), so it reads -1 % of the x motion.
  //  - tz <- x +1.0 %: tz = (x_1 - x_2) / b from two x beams over the baseline b ~ 1 m; a 1 %
  //    gain mismatch between them (wavelength compensation, cosine error) reads 1 % of x as tz.
  //  - z <- x -1.2 %: z is measured through a 45 deg mirror on the stage's x side, whose optical
  //    path changes by x + z; z is the difference with the x beam, and a 1.2 % mismatch (mirror
  //    angle ~6 mrad off 45 deg, beam gain) leaves -1.2 % of x in z.
  //  - tx <- x +1.0 %: tx = (z_1 - z_2) / b from two such 45 deg z sensors at y = +0.5 m and
  //    -0.5 m (baseline b = 1 m); their residuals differ (-0.7 % and -1.7 %: the mean is the
  //    -1.2 % above, the difference 1 % over 1 m), so tx reads +1 % of x (nm -> nrad). This one works the other way
  //    in the error: S_x at 6.5 - 7.5 Hz is ~0.12-0.17 at -140 deg (the tight loop's net x force is
  //    nearly in anti-phase with the disturbance), so the x motion tx reads partly cancels tx's own
  //    canceller torque (same coarse-stage source); the filter removes that x motion and tx rises
  //    (~+1 %): the paper's "interaction ... from the x-axis is increased" on theta_x.
  // Each is inside the loop of its axis: the y, tz, z, tx loops see it as an output disturbance, so
  // it shows in their errors scaled by S_ll at the x error's frequencies (0.12 at 6.54 Hz).
  Mat6 S = Mat6::Identity();
  using A = Axis;
  auto set = [&S](A o, A i, double v) { S(static_cast<int>(o), static_cast<int>(i)) = v; };
  set(A::x, A::y, 0.008);
  set(A::y, A::x, -0.010);
  set(A::x, A::tz, 0.005);
  set(A::y, A::tz, 0.007);
  set(A::tz, A::x, 0.010);
  set(A::tz, A::y, -0.012);
  set(A::z, A::x, -0.012);
  set(A::z, A::tx, 0.009);
  set(A::z, A::ty, -0.011);
  set(A::tx, A::z, 0.015);
  set(A::ty, A::z, 0.006);
  set(A::tx, A::ty, -0.005);
  set(A::ty, A::tx, 0.008);
  set(A::tx, A::y, 0.005);
  set(A::tx, A::x, 0.010);
  set(A::ty, A::x, -0.007);
  return S;
}

std::vector<FlexibleMode> default_flexible_modes(const PlantParams& r) {
  // One lightly damped mode per axis (plate/carriage bending, bearing-pad and motor-mount
  // modes), 120 - 245 Hz, modal gain 25 - 30 % of the rigid-body 1/m of its primary axis, with
  // 1 - 4 % participation of neighbouring axes (so the modes couple the axes a little).
  std::vector<FlexibleMode> m;
  auto mode = [&](double f, double z, double rel_gain, int primary, double mass,
                  std::initializer_list<std::pair<int, double>> in,
                  std::initializer_list<std::pair<int, double>> out) {
    FlexibleMode fm;
    fm.freq_hz = f;
    fm.damping = z;
    fm.modal_gain = rel_gain / mass;
    fm.shape_in = unit(primary);
    fm.shape_out = unit(primary);
    for (const auto& [i, v] : in) fm.shape_in(i) = v;
    for (const auto& [i, v] : out) fm.shape_out(i) = v;
    m.push_back(fm);
  };
  const int x = 0, y = 1, tz = 2, z = 3, tx = 4, ty = 5;
  mode(165.0, 0.015, 0.25, x, r.mass_x_kg, {{y, 0.02}, {ty, 0.03}}, {{ty, 0.025}, {tz, 0.01}});
  mode(140.0, 0.020, 0.30, y, r.mass_y_kg, {{x, 0.015}, {tx, 0.03}}, {{tx, 0.02}, {tz, 0.015}});
  mode(190.0, 0.012, 0.30, tz, r.inertia_tz_kgm2, {{x, 0.02}, {y, 0.03}}, {{x, 0.01}, {y, 0.02}});
  mode(120.0, 0.020, 0.30, z, r.mass_z_kg, {{tx, 0.03}, {ty, 0.02}}, {{tx, 0.04}, {ty, 0.02}});
  mode(210.0, 0.015, 0.25, tx, r.inertia_tx_kgm2, {{z, 0.03}, {y, 0.01}}, {{z, 0.02}, {ty, 0.015}});
  mode(245.0, 0.010, 0.25, ty, r.inertia_ty_kgm2, {{z, 0.02}, {x, 0.02}}, {{z, 0.03}, {x, 0.01}});
  return m;
}

PlantParams PlantParams::defaults() {
  PlantParams p;
  p.sensor_crosstalk = default_sensor_crosstalk();
  p.modes = default_flexible_modes(p);
  return p;
}

Vec6 PlantParams::rigid_body_mass() const {
  Vec6 m;
  m << mass_x_kg, mass_y_kg, inertia_tz_kgm2, mass_z_kg, inertia_tx_kgm2, inertia_ty_kgm2;
  return m;
}

Vec6 PlantParams::sensor_gain() const {
  Vec6 k;
  k << sensor_count_per_m, sensor_count_per_m, sensor_count_per_rad, sensor_count_per_m,
      sensor_count_per_rad, sensor_count_per_rad;
  return k;
}

void PlantParams::validate() const {
  auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  require(positive(mass_x_kg), "mass_x_kg", "must be finite and > 0 kg");
  require(positive(mass_y_kg), "mass_y_kg", "must be finite and > 0 kg");
  require(positive(mass_z_kg), "mass_z_kg", "must be finite and > 0 kg");
  require(positive(inertia_tz_kgm2), "inertia_tz_kgm2", "must be finite and > 0 kg m^2");
  require(positive(inertia_tx_kgm2), "inertia_tx_kgm2", "must be finite and > 0 kg m^2");
  require(positive(inertia_ty_kgm2), "inertia_ty_kgm2", "must be finite and > 0 kg m^2");
  require(finite3(fx_point_m), "fx_point_m", "must be finite (m)");
  require(finite3(fy_point_m), "fy_point_m", "must be finite (m)");
  require(finite3(fz_point_m), "fz_point_m", "must be finite (m)");
  require(finite3(sensor_point_m), "sensor_point_m", "must be finite (m)");
  require(sensor_crosstalk.allFinite(), "sensor_crosstalk", "must be finite");
  require(std::abs(sensor_crosstalk.determinant()) > 1e-6, "sensor_crosstalk", "must be nonsingular");
  require(positive(control_sample_period_s), "control_sample_period_s", "must be finite and > 0 s");
  require(std::isfinite(delay_s) && delay_s >= 0.0, "delay_s", "must be finite and >= 0 s");
  require(positive(sensor_count_per_m), "sensor_count_per_m", "must be finite and > 0");
  require(positive(sensor_count_per_rad), "sensor_count_per_rad", "must be finite and > 0");
  const double f_nyq = 0.5 / control_sample_period_s;
  for (std::size_t i = 0; i < modes.size(); ++i) {
    const FlexibleMode& m = modes[i];
    const std::string f = "modes[" + std::to_string(i) + "].";
    require(std::isfinite(m.freq_hz) && m.freq_hz > 0.0 && m.freq_hz < f_nyq, f + "freq_hz",
            "must lie in (0, " + std::to_string(f_nyq) + ") Hz (Nyquist of control_sample_period_s)");
    require(std::isfinite(m.damping) && m.damping >= 0.0, f + "damping", "must be finite and >= 0");
    require(std::isfinite(m.modal_gain), f + "modal_gain", "must be finite");
    require(m.shape_in.allFinite(), f + "shape_in", "must be finite");
    require(m.shape_out.allFinite(), f + "shape_out", "must be finite");
  }
}

Mat6 input_coupling_matrix(const PlantParams& p) {
  // Generalized force order (F_x, F_y, T_z, F_z, T_x, T_y); T = r x F.
  constexpr int X = 0, Y = 1, TZ = 2, Z = 3, TX = 4, TY = 5;
  Mat6 B = Mat6::Identity();
  const Eigen::Vector3d& a = p.fx_point_m;  // F = (f, 0, 0): T = (0, a_z f, -a_y f)
  B(TY, X) = a.z();
  B(TZ, X) = -a.y();
  const Eigen::Vector3d& b = p.fy_point_m;  // F = (0, f, 0): T = (-b_z f, 0, b_x f)
  B(TX, Y) = -b.z();
  B(TZ, Y) = b.x();
  const Eigen::Vector3d& c = p.fz_point_m;  // F = (0, 0, f): T = (c_y f, -c_x f, 0)
  B(TX, Z) = c.y();
  B(TY, Z) = -c.x();
  return B;
}

Mat6 output_geometry_matrix(const PlantParams& p) {
  // d = t + theta x r, theta = (tx, ty, tz): (ty r_z - tz r_y, tz r_x - tx r_z, tx r_y - ty r_x).
  constexpr int X = 0, Y = 1, TZ = 2, Z = 3, TX = 4, TY = 5;
  const Eigen::Vector3d& r = p.sensor_point_m;
  Mat6 C = Mat6::Identity();
  C(X, TY) = r.z();
  C(X, TZ) = -r.y();
  C(Y, TZ) = r.x();
  C(Y, TX) = -r.z();
  C(Z, TX) = r.y();
  C(Z, TY) = -r.x();
  return C;
}

StagePlant::StagePlant(PlantParams p) : p_(std::move(p)) {
  p_.validate();
  const int nm = static_cast<int>(p_.modes.size());
  const int n = 12 + 2 * nm;
  ss_.A = Eigen::MatrixXd::Zero(n, n);
  ss_.B = Eigen::MatrixXd::Zero(n, 6);
  ss_.C = Eigen::MatrixXd::Zero(6, n);
  ss_.D = Eigen::MatrixXd::Zero(6, 6);
  const Mat6 Bg = input_coupling_matrix(p_);
  const Vec6 m = p_.rigid_body_mass();
  const Mat6 out = p_.sensor_crosstalk * p_.sensor_gain().asDiagonal();  // S_c K_s
  const Mat6 Cs = out * output_geometry_matrix(p_);
  for (int l = 0; l < 6; ++l) {
    ss_.A(2 * l, 2 * l + 1) = 1.0;                    // q' = v
    ss_.B.row(2 * l + 1) = Bg.row(l) / m(l);          // v' = M^-1 Bg u  (m/s^2 or rad/s^2)
    ss_.C.col(2 * l) = Cs.col(l);                     // count
  }
  for (int i = 0; i < nm; ++i) {
    const FlexibleMode& md = p_.modes[i];
    const double w = 2.0 * kPi * md.freq_hz;
    const int o = 12 + 2 * i;  // (eta, eta'/w)
    ss_.A(o, o + 1) = w;
    ss_.A(o + 1, o) = -w;
    ss_.A(o + 1, o + 1) = -2.0 * md.damping * w;
    ss_.B.row(o + 1) = (md.modal_gain / w) * md.shape_in.transpose();
    ss_.C.col(o) = out * md.shape_out;
  }
}

Mat6c StagePlant::frf(double f_hz) const {
  if (!(f_hz > 0.0) || !std::isfinite(f_hz)) throw std::invalid_argument("StagePlant::frf: f_hz must be finite and > 0");
  const double w = 2.0 * kPi * f_hz;
  const cdouble s(0.0, w);
  const Vec6 m = p_.rigid_body_mass();
  Mat6c G = Mat6c::Zero();
  // rigid: Cg diag(1/(m s^2)) Bg
  const Mat6 Cg = output_geometry_matrix(p_), Bg = input_coupling_matrix(p_);
  Vec6c inv_ms2;
  for (int l = 0; l < 6; ++l) inv_ms2(l) = 1.0 / (m(l) * s * s);
  G = Cg.cast<cdouble>() * inv_ms2.asDiagonal() * Bg.cast<cdouble>();
  for (const FlexibleMode& md : p_.modes) {
    const double wi = 2.0 * kPi * md.freq_hz;
    const cdouble den = s * s + 2.0 * md.damping * wi * s + wi * wi;
    G += (md.modal_gain / den) * (md.shape_out * md.shape_in.transpose()).cast<cdouble>();
  }
  const Mat6 out = p_.sensor_crosstalk * p_.sensor_gain().asDiagonal();
  return std::exp(-s * p_.delay_s) * (out.cast<cdouble>() * G);
}

PlantFrf StagePlant::frf(const std::vector<double>& f_hz) const {
  PlantFrf r;
  r.freq_hz = f_hz;
  r.P.reserve(f_hz.size());
  for (std::size_t k = 0; k < f_hz.size(); ++k) {
    if (k > 0 && !(f_hz[k] > f_hz[k - 1])) throw std::invalid_argument("StagePlant::frf: frequencies must be strictly increasing");
    r.P.push_back(frf(f_hz[k]));
  }
  return r;
}

namespace {
// tau = l Ts + tau_f, with tau/Ts within 1e-9 of an integer snapped to it.
void split_delay(double tau, double Ts, int& l, double& tau_f) {
  const double r = tau / Ts;
  double lr = std::floor(r);
  if (r - lr > 1.0 - 1e-9) lr += 1.0;
  l = static_cast<int>(lr);
  tau_f = tau - lr * Ts;
  if (tau_f < 1e-9 * Ts) tau_f = 0.0;
}
}  // namespace

int StagePlant::delay_buffer_samples(double Ts_s) const {
  if (!(Ts_s > 0.0) || !std::isfinite(Ts_s)) throw std::invalid_argument("StagePlant: Ts_s must be finite and > 0");
  int l;
  double tf;
  split_delay(p_.delay_s, Ts_s, l, tf);
  return tf > 0.0 ? l + 1 : l;
}

DiscreteStateSpace StagePlant::discrete(double Ts_s) const {
  if (!(Ts_s > 0.0) || !std::isfinite(Ts_s)) throw std::invalid_argument("StagePlant::discrete: Ts_s must be finite and > 0");
  for (std::size_t i = 0; i < p_.modes.size(); ++i)
    if (!(p_.modes[i].freq_hz < 0.5 / Ts_s))
      throw std::invalid_argument("StagePlant::discrete: modes[" + std::to_string(i) +
                                  "].freq_hz is not below the Nyquist frequency of Ts_s");
  int l;
  double tau_f;
  split_delay(p_.delay_s, Ts_s, l, tau_f);
  const int nb = tau_f > 0.0 ? l + 1 : l;  // buffered past inputs u[k-1] .. u[k-nb]
  const Eigen::Index n = ss_.states();
  const Eigen::Index N = n + 6 * nb;
  DiscreteStateSpace d = zero_discrete_system(N, 6, 6, Ts_s);
  d.C.leftCols(n) = ss_.C;
  Eigen::MatrixXd Phi, Gam;
  zoh_matrices(ss_.A, ss_.B, Ts_s, Phi, Gam);
  d.A.topLeftCorner(n, n) = Phi;
  // position of u[k-j] : j = 0 -> input, j >= 1 -> buffer state n + 6 (j-1)
  auto add_input_term = [&](int j, const Eigen::MatrixXd& G) {
    if (j == 0)
      d.B.topRows(n) += G;
    else
      d.A.block(0, n + 6 * (j - 1), n, 6) += G;
  };
  if (tau_f == 0.0) {
    add_input_term(l, Gam);
  } else {
    Eigen::MatrixXd Phi0, G0, Phif, Gf;
    zoh_matrices(ss_.A, ss_.B, Ts_s - tau_f, Phi0, G0);
    zoh_matrices(ss_.A, ss_.B, tau_f, Phif, Gf);
    add_input_term(l, G0);               // u[k-l] over [k Ts + tau_f, (k+1) Ts)
    add_input_term(l + 1, Phi0 * Gf);    // u[k-l-1] over [k Ts, k Ts + tau_f)
  }
  if (nb > 0) {
    d.B.block(n, 0, 6, 6) = Eigen::MatrixXd::Identity(6, 6);  // w_1[k+1] = u[k]
    for (int j = 1; j < nb; ++j)                                // w_{j+1}[k+1] = w_j[k]
      d.A.block(n + 6 * j, n + 6 * (j - 1), 6, 6) = Eigen::MatrixXd::Identity(6, 6);
  }
  return d;
}

}  // namespace scantwin::twin
