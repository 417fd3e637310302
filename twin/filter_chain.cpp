#include "twin/filter_chain.h"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <stdexcept>
#include <string>

#include "twin/peak_filter_section.h"

namespace scantwin::twin {

void FilterSectionModel::validate() const {
  const Eigen::Index n = delta.rows();
  if (delta.cols() != n || b.size() != n || c.size() != n)
    throw std::invalid_argument("filter section: Delta must be n x n with b and c of n entries (n = " +
                                std::to_string(n) + ")");
  if (!delta.allFinite() || !b.allFinite() || !c.allFinite() || !std::isfinite(d))
    throw std::invalid_argument("filter section: non-finite coefficient");
}

cdouble FilterSectionModel::frf(double w_rad_s, double Ts_s) const {
  const double th = w_rad_s * Ts_s;
  // z - 1 = e^{j th} - 1 = 2 j sin(th/2) e^{j th/2} (no cancellation for small th)
  const cdouble zm1 = 2.0 * std::sin(0.5 * th) * cdouble(0.0, 1.0) * std::exp(cdouble(0.0, 0.5 * th));
  const Eigen::Index n = delta.rows();
  if (n == 0) return d;
  if (n == 2) {  // the common case, closed form: (M)^-1 = adj(M) / det(M)
    const cdouble m00 = zm1 - delta(0, 0), m01 = -delta(0, 1), m10 = -delta(1, 0), m11 = zm1 - delta(1, 1);
    const cdouble det = m00 * m11 - m01 * m10;
    const cdouble x0 = (m11 * b(0) - m01 * b(1)) / det, x1 = (-m10 * b(0) + m00 * b(1)) / det;
    return c(0) * x0 + c(1) * x1 + d;
  }
  const Eigen::MatrixXcd M = zm1 * Eigen::MatrixXcd::Identity(n, n) - delta.cast<cdouble>();
  const Eigen::VectorXcd x = M.partialPivLu().solve(b.cast<cdouble>());
  return (c.cast<cdouble>() * x)(0) + d;
}

FilterSectionModel peak_filter_section_model(const PeakFilter& p, double Ts_s) {
  const PeakFilterCoefficients k = peak_filter_coefficients(p, Ts_s);  // validates
  FilterSectionModel s;
  s.delta.resize(2, 2);
  s.delta << k.sigma_minus_1, -k.omega_d, k.omega_d, k.sigma_minus_1;
  s.b = Eigen::Vector2d(1.0, 0.0);
  s.c = Eigen::RowVector2d(k.c1, k.c2);
  s.d = 1.0 + k.g;
  return s;
}

FilterSectionModel lead_lag_section_model(const LeadLag& c, double Ts_s) {
  const PeakFilterCoefficients k = lead_lag_coefficients(c, Ts_s);  // validates; omega_d = 0, c2 = 0
  FilterSectionModel s;
  s.delta = Eigen::MatrixXd::Constant(1, 1, k.sigma_minus_1);
  s.b = Eigen::VectorXd::Constant(1, 1.0);
  s.c = Eigen::RowVectorXd::Constant(1, k.c1);
  s.d = 1.0 + k.g;
  return s;
}

cdouble filter_chain_frf(const FilterChain& chain, double w_rad_s, double Ts_s) {
  cdouble f = 1.0;
  for (const auto& s : chain) f *= s.frf(w_rad_s, Ts_s);
  return f;
}

DiscreteStateSpace filter_chain_state_space(const FilterChain& chain, double Ts_s) {
  Eigen::Index n = 0;
  for (const auto& s : chain) {
    s.validate();
    n += s.delta.rows();
  }
  DiscreteStateSpace f = zero_discrete_system(n, 1, 1, Ts_s);
  // Series, section i after sections 0..i-1: x_i+ = A_i x_i + b_i (C_prev x_prev + D_prev u),
  // y = c_i x_i + d_i (C_prev x_prev + D_prev u). Built up row block by row block.
  Eigen::RowVectorXd Cp = Eigen::RowVectorXd::Zero(n);  // output of the chain so far, as a row over all states
  double Dp = 1.0;
  Eigen::Index o = 0;
  for (const auto& s : chain) {
    const Eigen::Index m = s.delta.rows();
    f.A.block(o, o, m, m) = Eigen::MatrixXd::Identity(m, m) + s.delta;
    f.A.middleRows(o, m) += s.b * Cp;
    f.B.middleRows(o, m) = s.b * Dp;
    Eigen::RowVectorXd C = s.d * Cp;
    C.segment(o, m) += s.c;
    Cp = C;
    Dp *= s.d;
    o += m;
  }
  f.C.row(0) = Cp;
  f.D(0, 0) = Dp;
  return f;
}

std::vector<FilterFeature> filter_chain_features(const FilterChain& chain, double Ts_s) {
  std::vector<FilterFeature> out;
  for (const auto& s : chain) {
    s.validate();
    if (s.delta.rows() == 0) continue;
    const Eigen::EigenSolver<Eigen::MatrixXd> es(s.delta, false);
    for (Eigen::Index i = 0; i < es.eigenvalues().size(); ++i) {
      const cdouble mu = es.eigenvalues()(i);
      const cdouble lambda = 1.0 + mu;
      // ln|lambda| = 0.5 log1p(2 Re mu + |mu|^2), accurate for |mu| << 1
      const double ln_r = 0.5 * std::log1p(2.0 * mu.real() + std::norm(mu));
      out.push_back({std::abs(std::arg(lambda)) / Ts_s, -ln_r / Ts_s});
    }
  }
  return out;
}

}  // namespace scantwin::twin
