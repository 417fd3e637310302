// Linear time-invariant building blocks of the twin: continuous/discrete state space, exact ZOH
// discretization, frequency responses, SISO transfer functions (polynomials in s), the prewarped
// Tustin transform to second-order sections (SOS) and a numerically sound SOS realization.
//
// Conventions: time in s, angular frequency w in rad/s, f in Hz. Polynomials are stored in
// DESCENDING powers: p = {p0, p1, ..., pn} means p0 s^n + p1 s^(n-1) + ... + pn.
#pragma once

#include <Eigen/Dense>
#include <complex>
#include <vector>

namespace scantwin::twin {

using cdouble = std::complex<double>;

// Continuous time: x' = A x + B u, y = C x + D u.
struct StateSpace {
  Eigen::MatrixXd A, B, C, D;
  Eigen::Index states() const { return A.rows(); }
  Eigen::Index inputs() const { return B.cols(); }
  Eigen::Index outputs() const { return C.rows(); }
  // Throws std::invalid_argument on inconsistent dimensions or non-finite entries.
  void validate() const;
};

// Discrete time: x[k+1] = A x[k] + B u[k], y[k] = C x[k] + D u[k], sample period Ts_s (s).
struct DiscreteStateSpace {
  Eigen::MatrixXd A, B, C, D;
  double Ts_s = 0.0;
  Eigen::Index states() const { return A.rows(); }
  Eigen::Index inputs() const { return B.cols(); }
  Eigen::Index outputs() const { return C.rows(); }
  void validate() const;  // also Ts_s > 0 and finite
};

// All-zero matrices of these sizes (states, inputs, outputs): a system to fill in block by block.
DiscreteStateSpace zero_discrete_system(Eigen::Index states, Eigen::Index inputs, Eigen::Index outputs, double Ts_s);

// Exact zero-order-hold discretization: expm([[A B];[0 0]] Ts) = [[Ad Bd];[0 I]], C, D unchanged.
DiscreteStateSpace zoh_discretize(const StateSpace& sys, double Ts_s);

// Phi(h) = e^{A h} and Gamma(h) = int_0^h e^{A s} ds B, from one augmented matrix exponential.
void zoh_matrices(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, double h_s,
                  Eigen::MatrixXd& Phi, Eigen::MatrixXd& Gamma);

// C (j w I - A)^-1 B + D (solved with a complex LU, never an explicit inverse).
Eigen::MatrixXcd frequency_response(const StateSpace& sys, double w_rad_s);
// C (z I - A)^-1 B + D at z = e^{j w Ts}.
Eigen::MatrixXcd frequency_response(const DiscreteStateSpace& sys, double w_rad_s);

// Largest eigenvalue modulus of A (discrete: < 1 means asymptotically stable), computed on the
// balanced matrix (balance_scaling), so mixed-unit closed loops (m, count, N) are accurate.
double spectral_radius(const Eigen::MatrixXd& A);
// Eigenvalues after diagonal power-of-2 balancing (LAPACK dgebal-style, exact similarity).
Eigen::VectorXcd eigenvalues_balanced(const Eigen::MatrixXd& A);
// The scaling d: D^-1 A D with D = diag(d) is balanced.
Eigen::VectorXd balance_scaling(const Eigen::MatrixXd& A);

// Polynomial helpers (descending powers).
cdouble polyval(const std::vector<double>& p, cdouble s);  // Horner
std::vector<double> polymul(const std::vector<double>& a, const std::vector<double>& b);
std::vector<double> polyadd(const std::vector<double>& a, const std::vector<double>& b);
// Roots via the eigenvalues of the companion matrix (leading zeros are stripped).
std::vector<cdouble> polyroots(const std::vector<double>& p);

// SISO rational transfer function H(s) = num(s) / den(s), proper (deg num <= deg den).
struct TransferFunction {
  std::vector<double> num{1.0};
  std::vector<double> den{1.0};
  int order() const;                     // degree of den (after stripping leading zeros)
  cdouble eval(cdouble s) const;         // num(s)/den(s), Horner
  cdouble frf(double w_rad_s) const { return eval(cdouble(0.0, w_rad_s)); }
  void validate() const;                 // finite, den != 0, proper
};
TransferFunction operator*(const TransferFunction& a, const TransferFunction& b);
TransferFunction operator+(const TransferFunction& a, const TransferFunction& b);

// One discrete second-order section
//   H(z) = (b0 + b1 z^-1 + b2 z^-2) / (1 + a1 z^-1 + a2 z^-2)   (a0 normalized to 1).
struct Biquad {
  double b0 = 1.0, b1 = 0.0, b2 = 0.0;
  double a1 = 0.0, a2 = 0.0;
  cdouble frf(double w_rad_s, double Ts_s) const;
};

// A cascade of second-order sections with an overall gain, sample period Ts_s.
struct SosCascade {
  std::vector<Biquad> sections;
  double gain = 1.0;
  double Ts_s = 0.0;
  cdouble frf(double w_rad_s) const;
  // State-space realization (2 states per section, chained, TDF-II states); for assembling dense
  // benchmark/"floor" models and for eigenvalue checks.
  DiscreteStateSpace state_space() const;
};

// Bilinear (Tustin) transform with prewarping: s = c (z - 1)/(z + 1), c = w_p / tan(w_p Ts / 2),
// so H_d(e^{j w_p Ts}) = H(j w_p) exactly. w_prewarp_rad_s = 0 means plain Tustin (c = 2/Ts).
// Any order: num and den are factored into real first/second-order factors (polyroots), paired
// into sections; requires w_p < pi/Ts.
SosCascade tustin_prewarped(const TransferFunction& tf, double Ts_s, double w_prewarp_rad_s);
// Exactly one section (order <= 2), coefficients computed directly from the polynomials.
Biquad tustin_biquad(const TransferFunction& tf_order_le_2, double Ts_s, double w_prewarp_rad_s);

// Run-time SOS filter: each section in transposed direct form II (two states per section).
class SosFilter {
 public:
  SosFilter() = default;
  explicit SosFilter(SosCascade sos);
  double step(double in);
  void reset();
  const SosCascade& cascade() const { return sos_; }

 private:
  SosCascade sos_;
  std::vector<double> s1_, s2_;
};

}  // namespace scantwin::twin
