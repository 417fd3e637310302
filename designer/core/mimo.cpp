#include "designer/core/mimo.h"

#include <Eigen/LU>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace scantwin::designer {

namespace {
// sigma_min(A) = 1 / sigma_max(A^-1) = 1 / sqrt(lambda_max(B^H B)), B = A^-1 from the LU the
// determinant needs already: the largest eigenvalue of a Hermitian matrix is computed to relative
// accuracy ~eps (the smallest singular value from A^H A directly would lose cond(A)^2), and one 6x6
// Hermitian eigenvalue problem costs a fraction of a Jacobi SVD.
double min_singular_value(const Eigen::PartialPivLU<Mat6c>& lu) {
  const Mat6c B = lu.inverse();
  const Mat6c H = B.adjoint() * B;
  const double l_max = Eigen::SelfAdjointEigenSolver<Mat6c>(H, Eigen::EigenvaluesOnly).eigenvalues().maxCoeff();
  return 1.0 / std::sqrt(l_max);
}
}  // namespace

MimoCheck check_mimo(const PlantFrf& plant, const ControllerFrf& controller, const CascadeSet& filters) {
  const std::size_t n = plant.size();
  if (n < 2 || plant.P.size() != n || controller.size() != n || controller.C.size() != n)
    throw std::invalid_argument("check_mimo: plant and controller need the same >= 2 frequency points");
  for (const Cascade& c : filters)
    for (const FilterSection& s : c) {
      const bool ok = s.kind == FilterSection::Kind::Peak
                          ? std::isfinite(s.omega_rad_s) && s.omega_rad_s > 0.0 && std::isfinite(s.rho) &&
                                std::isfinite(s.eta) && s.eta >= 0.0
                          : std::isfinite(s.w_z_rad_s) && std::isfinite(s.w_p_rad_s) && s.w_z_rad_s > 0.0 &&
                                s.w_p_rad_s > 0.0;
      if (!ok) throw std::invalid_argument("check_mimo: a filter section has non-finite or non-positive coefficients");
    }
  MimoCheck m;
  m.points = static_cast<int>(n);
  m.min_sv = m.min_sv_plain = INFINITY;
  double phase = 0.0;  // unwrapped arg r over the grid
  bool low_end_model = false;  // the contour below the grid from the filters' closed form
  cdouble r_prev, r_first;
  for (std::size_t k = 0; k < n; ++k) {
    const double w = 2.0 * M_PI * plant.freq_hz[k];
    Vec6c F;
    for (int a = 0; a < kNumAxes; ++a) F(a) = cascade_frf(filters[static_cast<std::size_t>(a)], w);
    const Mat6c PC = plant.P[k] * controller.C[k].asDiagonal();
    const Mat6c A_plain = Mat6c::Identity() + PC;
    const Mat6c A = Mat6c::Identity() + PC * F.asDiagonal();
    const Eigen::PartialPivLU<Mat6c> lu(A), lu_plain(A_plain);
    const cdouble r = lu.determinant() / lu_plain.determinant();
    if (!std::isfinite(r.real()) || !std::isfinite(r.imag()) || r == 0.0) {
      m.resolved = false;
      m.end_deviation = INFINITY;
      return m;  // det(I + P C F) = 0 on the grid: a closed-loop pole on the axis
    }
    if (k == 0) {
      r_first = r;
      // Below the grid |P C| >> 1 (integral action), so r ~ det F = prod_l F_l(j w), known in closed
      // form: its phase from DC (F = 1) to f_first, evaluated densely, opens the contour where r at
      // f_first matches it; else the straight segment from 1 (resolved only if |r - 1| < 1).
      cdouble prev_d(1.0, 0.0);
      double low = 0.0;
      for (int i = 0; i <= 400; ++i) {
        const double wi = w * std::pow(10.0, -6.0 + 6.0 * i / 400.0);
        cdouble dv(1.0, 0.0);
        for (int a = 0; a < kNumAxes; ++a) dv *= cascade_frf(filters[static_cast<std::size_t>(a)], wi);
        low += std::arg(dv / prev_d);
        prev_d = dv;
      }
      const cdouble det_f = prev_d;
      low_end_model = std::abs(r / det_f - 1.0) < 0.5;
      phase = low_end_model ? low + std::arg(r / det_f) : std::arg(r);
    } else {
      const double step = std::arg(r / r_prev);
      m.max_phase_step_deg = std::max(m.max_phase_step_deg, std::abs(step) * 180.0 / M_PI);
      phase += step;
    }
    r_prev = r;
    const double sv = min_singular_value(lu);
    const double sv0 = min_singular_value(lu_plain);
    if (sv < m.min_sv) {
      m.min_sv = sv;
      m.min_sv_f_hz = plant.freq_hz[k];
    }
    if (sv0 < m.min_sv_plain) {
      m.min_sv_plain = sv0;
      m.min_sv_plain_f_hz = plant.freq_hz[k];
    }
  }
  phase -= std::arg(r_prev);  // from r(f_last) back to r = 1 beyond the grid
  m.winding_turns = phase / (2.0 * M_PI);
  m.encirclement_change = static_cast<int>(std::lround(2.0 * m.winding_turns));
  m.end_deviation = std::max(low_end_model ? 0.0 : std::abs(r_first - 1.0), std::abs(r_prev - 1.0));
  m.resolved = m.max_phase_step_deg < 90.0 && m.end_deviation < 1.0;
  return m;
}

std::string MimoCheck::summary() const {
  std::ostringstream s;
  s.precision(4);
  s << (stable() ? "MIMO loop stable" : resolved ? "MIMO loop UNSTABLE" : "MIMO check not resolved by the FRF grid")
    << " (generalized Nyquist: det(I + P C F) encircles the origin " << encirclement_change
    << " times more than det(I + P C); largest phase step " << max_phase_step_deg << " deg, |r - 1| at the grid ends "
    << end_deviation << "); min singular value of I + P C F " << min_sv << " at " << min_sv_f_hz
    << " Hz (without filters " << min_sv_plain << " at " << min_sv_plain_f_hz << " Hz)";
  return s.str();
}

}  // namespace scantwin::designer
