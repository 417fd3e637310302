#include "designer/core/mimo.h"

#include <algorithm>
#include <vector>

#include "designer/core/cascade.h"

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

// Between-point evaluation near narrow peaks (cascade.h narrow_peak_intervals).
constexpr double kSmoothPhaseRad = M_PI / 8.0;     // arg det(I + P C), arg P_ll C_l between the two FRF points
constexpr double kMaxRefinedStepRad = M_PI / 4.0;  // arg r between evaluated points there

// An entry of P C between two FRF points at t in (0, 1): log-magnitude and phase linear in log f (the
// identification's own interpolation, exact for power laws), linear where an end is 0.
cdouble interpolate_entry(cdouble a, cdouble b, double t) {
  if (!(std::abs(a) > 0.0) || !(std::abs(b) > 0.0)) return a + t * (b - a);
  return std::polar(std::abs(a) * std::pow(std::abs(b) / std::abs(a), t), std::arg(a) + t * std::arg(b / a));
}

// The loop without filters is smooth between two FRF points (what the interpolation needs).
bool smooth_between(const Mat6c& PC_a, const Mat6c& PC_b) {
  const cdouble da = (Mat6c::Identity() + PC_a).partialPivLu().determinant();
  const cdouble db = (Mat6c::Identity() + PC_b).partialPivLu().determinant();
  if (!(std::abs(std::arg(db / da)) <= kSmoothPhaseRad)) return false;
  for (int a = 0; a < kNumAxes; ++a)
    if (std::abs(PC_a(a, a)) > 0.0 && !(std::abs(std::arg(PC_b(a, a) / PC_a(a, a))) <= kSmoothPhaseRad)) return false;
  return true;
}

// The verdict where the count cannot be shown between the FRF points.
MimoCheck unresolved_check(std::size_t n) {
  MimoCheck m;
  m.points = static_cast<int>(n);
  m.resolved = false;
  m.end_deviation = INFINITY;
  return m;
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
  // Narrow peaks (cascade.h): r is also evaluated between the FRF points there, P C interpolated
  // entrywise (where det(I + P C) and every diagonal P_ll C_l are smooth between the two points).
  std::vector<RefinedInterval> refined, one;
  for (const Cascade& c : filters) {
    if (!narrow_peak_intervals(plant.freq_hz, c, one)) return unresolved_check(n);
    refined.insert(refined.end(), one.begin(), one.end());
  }
  std::sort(refined.begin(), refined.end(), [](const RefinedInterval& a, const RefinedInterval& b) {
    return a.k < b.k || (a.k == b.k && a.m > b.m);
  });
  refined.erase(std::unique(refined.begin(), refined.end(),
                            [](const RefinedInterval& a, const RefinedInterval& b) { return a.k == b.k; }),
                refined.end());
  std::size_t next_refined = 0;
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
    } else if (next_refined < refined.size() && refined[next_refined].k == k - 1) {
      const int sub = refined[next_refined++].m;
      const Mat6c PC_a = plant.P[k - 1] * controller.C[k - 1].asDiagonal();
      if (!smooth_between(PC_a, PC)) return unresolved_check(n);
      for (int i = 1; i <= sub; ++i) {
        const double t = static_cast<double>(i) / sub;
        cdouble ri = r;
        if (i < sub) {
          const double wi = 2.0 * M_PI * plant.freq_hz[k - 1] * std::pow(plant.freq_hz[k] / plant.freq_hz[k - 1], t);
          Mat6c PCi;
          for (int a = 0; a < kNumAxes; ++a)
            for (int b = 0; b < kNumAxes; ++b) PCi(a, b) = interpolate_entry(PC_a(a, b), PC(a, b), t);
          Vec6c Fi;
          for (int a = 0; a < kNumAxes; ++a) Fi(a) = cascade_frf(filters[static_cast<std::size_t>(a)], wi);
          ri = (Mat6c::Identity() + PCi * Fi.asDiagonal()).partialPivLu().determinant() /
               (Mat6c::Identity() + PCi).partialPivLu().determinant();
          if (!std::isfinite(ri.real()) || !std::isfinite(ri.imag()) || ri == 0.0) return unresolved_check(n);
        }
        const double step = std::arg(ri / r_prev);
        if (std::abs(step) >= kMaxRefinedStepRad) return unresolved_check(n);
        m.max_phase_step_deg = std::max(m.max_phase_step_deg, std::abs(step) * 180.0 / M_PI);
        phase += step;
        r_prev = ri;
      }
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
