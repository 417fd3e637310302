#include "twin/lti.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>
#include <unsupported/Eigen/MatrixFunctions>

namespace scantwin::twin {

namespace {

constexpr double kPi = 3.14159265358979323846;

void check_finite(const Eigen::MatrixXd& M, const char* what) {
  if (!M.allFinite()) throw std::invalid_argument(std::string("state space: matrix ") + what + " has non-finite entries");
}

void check_dims(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& C,
                const Eigen::MatrixXd& D) {
  if (A.rows() != A.cols()) throw std::invalid_argument("state space: A must be square");
  if (B.rows() != A.rows()) throw std::invalid_argument("state space: B must have as many rows as A");
  if (C.cols() != A.rows()) throw std::invalid_argument("state space: C must have as many columns as A");
  if (D.rows() != C.rows() || D.cols() != B.cols())
    throw std::invalid_argument("state space: D must be outputs x inputs");
  check_finite(A, "A");
  check_finite(B, "B");
  check_finite(C, "C");
  check_finite(D, "D");
}

std::vector<double> strip_leading_zeros(const std::vector<double>& p) {
  std::size_t k = 0;
  while (k + 1 < p.size() && p[k] == 0.0) ++k;
  return std::vector<double>(p.begin() + static_cast<std::ptrdiff_t>(k), p.end());
}

// Real factors of a polynomial: monic quadratics s^2 + a s + b (complex pairs) and monic linears
// s - r (real roots, including exact zeros). lead = leading coefficient.
struct RealFactors {
  double lead = 1.0;
  std::vector<std::array<double, 2>> quad;  // (a, b)
  std::vector<double> lin;                  // r
};

RealFactors real_factors(const std::vector<double>& p_in) {
  RealFactors f;
  std::vector<double> p = strip_leading_zeros(p_in);
  f.lead = p.front();
  if (f.lead == 0.0) throw std::invalid_argument("polynomial factorization: zero polynomial");
  const std::vector<cdouble> r = polyroots(p);
  std::vector<cdouble> upper;
  for (const cdouble& z : r) {
    const double scale = std::max(std::abs(z), 1e-300);
    if (std::abs(z.imag()) <= 1e-10 * scale)
      f.lin.push_back(z.real());
    else if (z.imag() > 0.0)
      upper.push_back(z);
  }
  const std::size_t n_lower = r.size() - f.lin.size() - upper.size();
  if (n_lower != upper.size())
    throw std::logic_error("polynomial factorization: complex roots do not come in conjugate pairs");
  for (const cdouble& z : upper) f.quad.push_back({-2.0 * z.real(), std::norm(z)});
  return f;
}

}  // namespace

void StateSpace::validate() const { check_dims(A, B, C, D); }

void DiscreteStateSpace::validate() const {
  check_dims(A, B, C, D);
  if (!(Ts_s > 0.0) || !std::isfinite(Ts_s))
    throw std::invalid_argument("discrete state space: Ts_s must be finite and > 0");
}

void zoh_matrices(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, double h_s,
                  Eigen::MatrixXd& Phi, Eigen::MatrixXd& Gamma) {
  if (!(h_s >= 0.0) || !std::isfinite(h_s)) throw std::invalid_argument("zoh_matrices: h_s must be finite and >= 0");
  if (A.rows() != A.cols() || B.rows() != A.rows())
    throw std::invalid_argument("zoh_matrices: A must be square and B must have as many rows as A");
  const Eigen::Index n = A.rows(), m = B.cols();
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(n + m, n + m);
  M.topLeftCorner(n, n) = A * h_s;
  M.topRightCorner(n, m) = B * h_s;
  const Eigen::MatrixXd E = M.exp();
  Phi = E.topLeftCorner(n, n);
  Gamma = E.topRightCorner(n, m);
}

DiscreteStateSpace zero_discrete_system(Eigen::Index states, Eigen::Index inputs, Eigen::Index outputs, double Ts_s) {
  DiscreteStateSpace d;
  d.Ts_s = Ts_s;
  d.A = Eigen::MatrixXd::Zero(states, states);
  d.B = Eigen::MatrixXd::Zero(states, inputs);
  d.C = Eigen::MatrixXd::Zero(outputs, states);
  d.D = Eigen::MatrixXd::Zero(outputs, inputs);
  return d;
}

DiscreteStateSpace zoh_discretize(const StateSpace& sys, double Ts_s) {
  sys.validate();
  if (!(Ts_s > 0.0) || !std::isfinite(Ts_s)) throw std::invalid_argument("zoh_discretize: Ts_s must be finite and > 0");
  DiscreteStateSpace d;
  zoh_matrices(sys.A, sys.B, Ts_s, d.A, d.B);
  d.C = sys.C;
  d.D = sys.D;
  d.Ts_s = Ts_s;
  return d;
}

namespace {
// C (s I - A)^-1 B + D at one complex point s (continuous j w, or discrete z).
template <class Sys>
Eigen::MatrixXcd transfer_at(const Sys& sys, cdouble s) {
  Eigen::MatrixXcd H = sys.D.template cast<cdouble>();
  if (sys.states() == 0) return H;
  Eigen::MatrixXcd M = -sys.A.template cast<cdouble>();
  M.diagonal().array() += s;
  const Eigen::MatrixXcd X = M.partialPivLu().solve(sys.B.template cast<cdouble>());
  H += sys.C.template cast<cdouble>() * X;
  return H;
}
}  // namespace

Eigen::MatrixXcd frequency_response(const StateSpace& sys, double w_rad_s) {
  sys.validate();
  return transfer_at(sys, cdouble(0.0, w_rad_s));
}

Eigen::MatrixXcd frequency_response(const DiscreteStateSpace& sys, double w_rad_s) {
  sys.validate();
  return transfer_at(sys, std::exp(cdouble(0.0, w_rad_s * sys.Ts_s)));
}

Eigen::VectorXd balance_scaling(const Eigen::MatrixXd& A) {
  // Parlett-Reinsch / LAPACK dgebal-style diagonal scaling by powers of 2 (exact in floating
  // point): D^-1 A D has rows and columns of comparable norm, which the unsymmetric eigensolver
  // needs when states have very different units (m, count, N).
  if (A.rows() != A.cols()) throw std::invalid_argument("balance_scaling: A must be square");
  const Eigen::Index n = A.rows();
  Eigen::VectorXd d = Eigen::VectorXd::Ones(n);
  Eigen::MatrixXd B = A;
  bool converged = false;
  for (int it = 0; it < 100 && !converged; ++it) {
    converged = true;
    for (Eigen::Index i = 0; i < n; ++i) {
      double c = 0.0, r = 0.0;
      for (Eigen::Index j = 0; j < n; ++j)
        if (j != i) {
          c += std::abs(B(j, i));
          r += std::abs(B(i, j));
        }
      if (c == 0.0 || r == 0.0) continue;
      double f = 1.0;
      const double s = c + r;
      while (c < r / 2.0) {
        c *= 2.0;
        r /= 2.0;
        f *= 2.0;
      }
      while (c >= r * 2.0) {
        c /= 2.0;
        r *= 2.0;
        f /= 2.0;
      }
      if ((c + r) < 0.95 * s) {
        converged = false;
        d(i) *= f;
        B.col(i) *= f;
        B.row(i) /= f;
      }
    }
  }
  return d;
}

Eigen::VectorXcd eigenvalues_balanced(const Eigen::MatrixXd& A) {
  if (A.rows() != A.cols()) throw std::invalid_argument("eigenvalues_balanced: A must be square");
  if (A.rows() == 0) return Eigen::VectorXcd();
  const Eigen::VectorXd d = balance_scaling(A);
  const Eigen::MatrixXd B = d.cwiseInverse().asDiagonal() * A * d.asDiagonal();
  Eigen::EigenSolver<Eigen::MatrixXd> es(B, false);
  if (es.info() != Eigen::Success) throw std::logic_error("eigenvalues: eigenvalue iteration failed");
  return es.eigenvalues();
}

double spectral_radius(const Eigen::MatrixXd& A) {
  if (A.rows() != A.cols()) throw std::invalid_argument("spectral_radius: A must be square");
  if (A.rows() == 0) return 0.0;
  return eigenvalues_balanced(A).cwiseAbs().maxCoeff();
}

cdouble polyval(const std::vector<double>& p, cdouble s) {
  cdouble acc(0.0, 0.0);
  for (double c : p) acc = acc * s + c;
  return acc;
}

std::vector<double> polymul(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.empty() || b.empty()) return {};
  std::vector<double> r(a.size() + b.size() - 1, 0.0);
  for (std::size_t i = 0; i < a.size(); ++i)
    for (std::size_t j = 0; j < b.size(); ++j) r[i + j] += a[i] * b[j];
  return r;
}

std::vector<double> polyadd(const std::vector<double>& a, const std::vector<double>& b) {
  const std::size_t n = std::max(a.size(), b.size());
  std::vector<double> r(n, 0.0);
  for (std::size_t i = 0; i < a.size(); ++i) r[n - a.size() + i] += a[i];
  for (std::size_t i = 0; i < b.size(); ++i) r[n - b.size() + i] += b[i];
  return r;
}

std::vector<cdouble> polyroots(const std::vector<double>& p_in) {
  for (double c : p_in)
    if (!std::isfinite(c)) throw std::invalid_argument("polyroots: non-finite coefficient");
  std::vector<double> p = strip_leading_zeros(p_in);
  if (p.empty() || p.front() == 0.0) throw std::invalid_argument("polyroots: zero polynomial");
  std::vector<cdouble> roots;
  // Exact roots at s = 0 (trailing zero coefficients): kept exact (integrators map to z = 1).
  while (p.size() > 1 && p.back() == 0.0) {
    p.pop_back();
    roots.emplace_back(0.0, 0.0);
  }
  const int n = static_cast<int>(p.size()) - 1;
  if (n == 0) return roots;
  // Scale s = w0 s' so that the scaled polynomial has |leading| = |constant| (balanced companion).
  const double w0 = std::pow(std::abs(p.back() / p.front()), 1.0 / n);
  std::vector<double> q(p.size());
  // q(s') = p(w0 s') / (p0 w0^n): coefficient of s'^(n-k) is p_k w0^(n-k) / (p0 w0^n) = p_k/(p0 w0^k)
  for (int k = 0; k <= n; ++k) q[k] = p[k] / (p.front() * std::pow(w0, k));
  Eigen::MatrixXd Cm = Eigen::MatrixXd::Zero(n, n);
  for (int k = 0; k < n; ++k) Cm(0, k) = -q[k + 1];
  for (int k = 1; k < n; ++k) Cm(k, k - 1) = 1.0;
  Eigen::EigenSolver<Eigen::MatrixXd> es(Cm, false);
  if (es.info() != Eigen::Success) throw std::logic_error("polyroots: eigenvalue iteration failed");
  for (int k = 0; k < n; ++k) {
    cdouble z = es.eigenvalues()(k) * w0;
    // one Newton step on the original polynomial to polish
    const cdouble f = polyval(p, z);
    cdouble dp(0.0, 0.0);
    for (int j = 0; j < n; ++j) dp = dp * z + p[j] * static_cast<double>(n - j);
    if (std::abs(dp) > 0.0) {
      const cdouble zn = z - f / dp;
      if (std::abs(polyval(p, zn)) < std::abs(f)) z = zn;
    }
    roots.push_back(z);
  }
  return roots;
}

int TransferFunction::order() const { return static_cast<int>(strip_leading_zeros(den).size()) - 1; }

cdouble TransferFunction::eval(cdouble s) const { return polyval(num, s) / polyval(den, s); }

void TransferFunction::validate() const {
  if (num.empty() || den.empty()) throw std::invalid_argument("TransferFunction: empty num or den");
  for (double c : num)
    if (!std::isfinite(c)) throw std::invalid_argument("TransferFunction: non-finite numerator coefficient");
  for (double c : den)
    if (!std::isfinite(c)) throw std::invalid_argument("TransferFunction: non-finite denominator coefficient");
  const auto d = strip_leading_zeros(den);
  if (d.front() == 0.0) throw std::invalid_argument("TransferFunction: denominator is zero");
  const auto nn = strip_leading_zeros(num);
  if (nn.size() > d.size()) throw std::invalid_argument("TransferFunction: improper (deg num > deg den)");
}

TransferFunction operator*(const TransferFunction& a, const TransferFunction& b) {
  return {polymul(a.num, b.num), polymul(a.den, b.den)};
}

TransferFunction operator+(const TransferFunction& a, const TransferFunction& b) {
  return {polyadd(polymul(a.num, b.den), polymul(b.num, a.den)), polymul(a.den, b.den)};
}

cdouble Biquad::frf(double w_rad_s, double Ts_s) const {
  // Evaluated around q = 1 (q = z^-1 = 1 + d) so poles/zeros near z = 1 (integrators, low
  // corners at a high sample rate) lose no accuracy to cancellation:
  //   p0 + p1 q + p2 q^2 = (p0 + p1 + p2) + (p1 + 2 p2) d + p2 d^2,
  //   d = e^{-j th} - 1 = -2 j sin(th/2) e^{-j th/2}.
  const double th = w_rad_s * Ts_s;
  const cdouble d = -2.0 * std::sin(0.5 * th) * cdouble(0.0, 1.0) * std::exp(cdouble(0.0, -0.5 * th));
  const cdouble num = (b0 + b1 + b2) + d * ((b1 + 2.0 * b2) + d * b2);
  const cdouble den = (1.0 + a1 + a2) + d * ((a1 + 2.0 * a2) + d * a2);
  return num / den;
}

cdouble SosCascade::frf(double w_rad_s) const {
  cdouble h(gain, 0.0);
  for (const Biquad& s : sections) h *= s.frf(w_rad_s, Ts_s);
  return h;
}

DiscreteStateSpace SosCascade::state_space() const {
  const Eigen::Index ns = static_cast<Eigen::Index>(sections.size());
  const Eigen::Index n = 2 * ns;
  DiscreteStateSpace d;
  d.Ts_s = Ts_s;
  d.A = Eigen::MatrixXd::Zero(n, n);
  d.B = Eigen::MatrixXd::Zero(n, 1);
  Eigen::RowVectorXd Cy = Eigen::RowVectorXd::Zero(n);  // current signal = Cy x + Dy u
  double Dy = gain;
  for (Eigen::Index i = 0; i < ns; ++i) {
    const Biquad& s = sections[static_cast<std::size_t>(i)];
    const Eigen::Index o = 2 * i;
    const double bs1 = s.b1 - s.a1 * s.b0, bs2 = s.b2 - s.a2 * s.b0;
    d.A.row(o) += bs1 * Cy;
    d.A.row(o + 1) += bs2 * Cy;
    d.A(o, o) += -s.a1;
    d.A(o, o + 1) += 1.0;
    d.A(o + 1, o) += -s.a2;
    d.B(o, 0) = bs1 * Dy;
    d.B(o + 1, 0) = bs2 * Dy;
    Eigen::RowVectorXd Cn = s.b0 * Cy;
    Cn(o) += 1.0;
    Cy = Cn;
    Dy = s.b0 * Dy;
  }
  d.C = Cy;
  d.D = Eigen::MatrixXd::Constant(1, 1, Dy);
  return d;
}

namespace {

double tustin_constant(double Ts_s, double w_prewarp_rad_s) {
  if (!(Ts_s > 0.0) || !std::isfinite(Ts_s)) throw std::invalid_argument("tustin: Ts_s must be finite and > 0");
  if (!(w_prewarp_rad_s >= 0.0) || !std::isfinite(w_prewarp_rad_s))
    throw std::invalid_argument("tustin: prewarp frequency must be finite and >= 0");
  if (w_prewarp_rad_s == 0.0) return 2.0 / Ts_s;
  if (!(w_prewarp_rad_s * Ts_s < kPi))
    throw std::invalid_argument("tustin: prewarp frequency must be below Nyquist (pi / Ts)");
  return w_prewarp_rad_s / std::tan(0.5 * w_prewarp_rad_s * Ts_s);
}

// alpha s^2 + beta s + gamma  ->  coefficients of q^0, q^1, q^2 (q = z^-1) of
// alpha c^2 (1-q)^2 + beta c (1-q)(1+q) + gamma (1+q)^2.
std::array<double, 3> tustin_quadratic(double alpha, double beta, double gamma, double c) {
  const double c2 = c * c;
  return {alpha * c2 + beta * c + gamma, 2.0 * (gamma - alpha * c2), alpha * c2 - beta * c + gamma};
}

}  // namespace

Biquad tustin_biquad(const TransferFunction& tf, double Ts_s, double w_prewarp_rad_s) {
  tf.validate();
  const auto d = strip_leading_zeros(tf.den);
  const auto nm = strip_leading_zeros(tf.num);
  if (d.size() > 3) throw std::invalid_argument("tustin_biquad: order > 2 (use tustin_prewarped)");
  const double c = tustin_constant(Ts_s, w_prewarp_rad_s);
  // Pad both to quadratics (alpha s^2 + beta s + gamma). An order-1 TF as a quadratic gets the
  // common factor (1+q) in num and den: avoid it by treating order 1 separately.
  auto pad = [](const std::vector<double>& p, std::size_t n) {
    std::vector<double> r(n, 0.0);
    for (std::size_t i = 0; i < p.size(); ++i) r[n - p.size() + i] = p[i];
    return r;
  };
  Biquad b;
  if (d.size() == 3) {
    const auto N = pad(nm, 3);
    const auto Nq = tustin_quadratic(N[0], N[1], N[2], c);
    const auto Dq = tustin_quadratic(d[0], d[1], d[2], c);
    b = {Nq[0] / Dq[0], Nq[1] / Dq[0], Nq[2] / Dq[0], Dq[1] / Dq[0], Dq[2] / Dq[0]};
  } else if (d.size() == 2) {
    const auto N = pad(nm, 2);
    // beta s + gamma -> (beta c + gamma) + (gamma - beta c) q
    const double n0 = N[0] * c + N[1], n1 = N[1] - N[0] * c;
    const double d0 = d[0] * c + d[1], d1 = d[1] - d[0] * c;
    b = {n0 / d0, n1 / d0, 0.0, d1 / d0, 0.0};
  } else {
    b = {nm.back() / d[0], 0.0, 0.0, 0.0, 0.0};
  }
  if (!std::isfinite(b.b0) || !std::isfinite(b.b1) || !std::isfinite(b.b2) || !std::isfinite(b.a1) ||
      !std::isfinite(b.a2))
    throw std::invalid_argument("tustin_biquad: non-finite coefficients (a root at s = -c maps to z = infinity)");
  return b;
}

SosCascade tustin_prewarped(const TransferFunction& tf, double Ts_s, double w_prewarp_rad_s) {
  tf.validate();
  const double c = tustin_constant(Ts_s, w_prewarp_rad_s);
  SosCascade out;
  out.Ts_s = Ts_s;
  const RealFactors N = real_factors(tf.num), D = real_factors(tf.den);
  const int nz = static_cast<int>(2 * N.quad.size() + N.lin.size());
  const int np = static_cast<int>(2 * D.quad.size() + D.lin.size());
  if (nz > np) throw std::invalid_argument("tustin_prewarped: improper transfer function");
  double gain = N.lead / D.lead;

  // Discrete factors in q = z^-1, each normalized so its q^0 coefficient is 1 (scale -> gain).
  using Poly = std::vector<double>;  // ascending powers of q
  auto lin_q = [&](double r, double& scale) {  // s - r -> (c - r) - (c + r) q
    const double a = c - r, bq = -(c + r);
    if (a == 0.0) throw std::invalid_argument("tustin_prewarped: root at s = c maps to z = infinity");
    scale *= a;
    return Poly{1.0, bq / a};
  };
  auto quad_q = [&](double a1, double b1, double& scale) {
    const auto t = tustin_quadratic(1.0, a1, b1, c);
    if (t[0] == 0.0) throw std::invalid_argument("tustin_prewarped: root at s = c maps to z = infinity");
    scale *= t[0];
    return Poly{1.0, t[1] / t[0], t[2] / t[0]};
  };
  std::vector<Poly> num_quads, num_lins, den_quads, den_lins;
  double sn = 1.0, sd = 1.0;
  for (const auto& q : N.quad) num_quads.push_back(quad_q(q[0], q[1], sn));
  for (double r : N.lin) num_lins.push_back(lin_q(r, sn));
  for (int k = 0; k < np - nz; ++k) num_lins.push_back(Poly{1.0, 1.0});  // (1 + q) per excess pole
  for (const auto& q : D.quad) den_quads.push_back(quad_q(q[0], q[1], sd));
  for (double r : D.lin) den_lins.push_back(lin_q(r, sd));
  gain *= sn / sd;

  // Sections: each denominator quadratic; denominator linears in pairs (one may be left alone).
  std::vector<Poly> sec_den = den_quads;
  for (std::size_t k = 0; k + 1 < den_lins.size(); k += 2) sec_den.push_back(polymul(den_lins[k], den_lins[k + 1]));
  if (den_lins.size() % 2 == 1) sec_den.push_back(den_lins.back());
  if (sec_den.empty()) sec_den.push_back(Poly{1.0});
  std::vector<Poly> sec_num(sec_den.size(), Poly{1.0});
  std::vector<int> room(sec_den.size());
  for (std::size_t k = 0; k < sec_den.size(); ++k) room[k] = static_cast<int>(sec_den[k].size()) - 1;
  // numerator quadratics first into sections with room 2, then linears
  std::size_t qi = 0;
  for (std::size_t k = 0; k < sec_den.size() && qi < num_quads.size(); ++k)
    if (room[k] == 2) {
      sec_num[k] = num_quads[qi++];
      room[k] = 0;
    }
  if (qi != num_quads.size()) throw std::logic_error("tustin_prewarped: could not place numerator quadratics");
  std::size_t li = 0;
  for (std::size_t k = 0; k < sec_den.size(); ++k)
    while (room[k] > 0 && li < num_lins.size()) {
      sec_num[k] = polymul(sec_num[k], num_lins[li++]);
      --room[k];
    }
  if (li != num_lins.size()) throw std::logic_error("tustin_prewarped: could not place numerator factors");
  for (std::size_t k = 0; k < sec_den.size(); ++k) {
    Poly n = sec_num[k], d = sec_den[k];
    n.resize(3, 0.0);
    d.resize(3, 0.0);
    out.sections.push_back(Biquad{n[0], n[1], n[2], d[1], d[2]});
  }
  out.gain = gain;
  if (!std::isfinite(out.gain)) throw std::invalid_argument("tustin_prewarped: non-finite gain");
  return out;
}

SosFilter::SosFilter(SosCascade sos) : sos_(std::move(sos)) { reset(); }

void SosFilter::reset() {
  s1_.assign(sos_.sections.size(), 0.0);
  s2_.assign(sos_.sections.size(), 0.0);
}

double SosFilter::step(double in) {
  double x = sos_.gain * in;
  for (std::size_t k = 0; k < sos_.sections.size(); ++k) {
    const Biquad& b = sos_.sections[k];
    const double y = b.b0 * x + s1_[k];
    s1_[k] = b.b1 * x - b.a1 * y + s2_[k];
    s2_[k] = b.b2 * x - b.a2 * y;
    x = y;
  }
  return x;
}

}  // namespace scantwin::twin
