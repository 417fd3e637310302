// The constraints of the peak-filter design problem (paper eqs. 12-22) on the FRF grid, for one axis l,
// the filters of the other axes being 1, and their direct evaluation (the independent checker).
//
// Notation per FRF point k (w_k = 2 pi f_k rad/s):
//   L0_k = P_ll(j w_k) C_l(j w_k)                  loop without filter
//   L_k  = L0_k F_n(j w_k, rho) / F_d(j w_k, eta)  loop with the peak filter (eq. 1)
//   |W_S,k| = alpha |d_l(j w_k)|                    eq. 12
// Constraints, written as normalized values g <= 0:
//   eq. 19  g = alpha |d_k| / |1 + L_k| - 1          (|S_ll W_S| <= 1, eq. 13)
//   eq. 20  g = 1 - |L_k + sigma| / r_m               (outside the gain/phase-margin circle, eqs. 14-15)
//   eq. 21  g = r_g,k / |1 + L_k| - 1, r_g,k = lambda_k |L_k| (eq. 17), only where lambda_k > 0
//   eq. 22  g = max(beta eta - rho, -eta, rho - 1)
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "designer/core/options.h"
#include "twin/frequency_response.h"
#include "twin/margins.h"

namespace scantwin::designer {


// Everything the constraints need, precomputed once per design.
struct DesignGrid {
  int axis = 0;
  double omega_rad_s = 0.0;
  std::vector<double> freq_hz, w_rad_s;
  std::vector<cdouble> L0;      // P_ll C_l
  std::vector<double> d;        // |d_l|, disturbance units
  std::vector<double> lambda;   // interaction index, 0 outside the Gershgorin band
  std::vector<double> lambda_raw;  // interaction index at every point (for reports)
  double sigma = 0.0, r_m = 0.0, beta = 2.0;
  std::optional<double> f_c_hz;    // first gain crossover of |L0|
  double band_lo_hz = 0.0, band_hi_hz = 0.0;  // Gershgorin band actually applied
  std::size_t size() const { return freq_hz.size(); }
};

// Throws std::invalid_argument for inconsistent sizes/grids, a non-positive omega or a bad axis.
DesignGrid make_design_grid(const PlantFrf& plant, const ControllerFrf& controller,
                            const DisturbanceSpectrum& disturbance, int axis, double omega_rad_s,
                            const Options& options);

// Loop with the filter at point k.
cdouble loop_with_filter(const DesignGrid& g, std::size_t k, double rho, double eta);

struct FamilyCheck {
  std::string name;          // "ws_19", "circle_20", "gershgorin_21"
  double worst = -INFINITY;  // max_k g_k (<= 0 holds)
  std::size_t worst_index = 0;
  double worst_f_hz = 0.0;
  int violations = 0;        // points with g > tol
  std::vector<double> violated_f_hz;  // up to 8 of them (first ones)
  std::vector<std::pair<double, double>> violated_ranges_hz;  // contiguous runs of violated FRF points [f_first, f_last]
  std::vector<std::pair<double, double>> active;  // (f_hz, g) at local maxima of g with g >= -active_tol
  bool applies = true;       // false for eq. 21 if lambda == 0 everywhere
};

struct ConstraintCheck {
  FamilyCheck ws_19, circle_20, gershgorin_21;
  double params_22 = 0.0;  // max(beta eta - rho, -eta, rho - 1)
  double tol = 0.0;
  bool holds() const {
    return ws_19.violations == 0 && circle_20.violations == 0 && gershgorin_21.violations == 0 && params_22 <= tol;
  }
  // One line naming each violated family and where, e.g. "eq. 20 (circle) violated at 3 points, worst 0.12 at 34.1 Hz".
  std::string violation_summary() const;
};

// Direct evaluation of eqs. 19-22 on the grid (no linearization, no solver). A point violates when
// g > tol. alpha = 0 skips eq. 19 (reported as worst = -1).
ConstraintCheck check_constraints(const DesignGrid& g, double rho, double eta, double alpha, double tol = 1e-9,
                                  double active_tol = 1e-3);

// Eqs. 19-21 evaluated directly on given loop values loop[k] = L_k (any filter, e.g. a cascade); params_22
// is left 0 (the caller adds its filter's eq. 22).
ConstraintCheck check_loop(const DesignGrid& g, const std::vector<cdouble>& loop, double alpha, double tol = 1e-9,
                           double active_tol = 1e-3);
// L_k with the single peak filter (omega = g.omega_rad_s) at every FRF point.
std::vector<cdouble> single_filter_loop(const DesignGrid& g, double rho, double eta);
// Eq. 19's closed-form alpha bound min_k |1 + L_k| / |d_k| for given loop values.
double alpha_limit_of(const DesignGrid& g, const std::vector<cdouble>& loop);

// Largest alpha for which eq. 19 holds with the filter fixed (closed form): min_k |1 + L_k| / |d_k|.
double alpha_limit(const DesignGrid& g, double rho, double eta);

// Margins of the loop with the filter (reported, not constrained directly).
struct Margins {
  std::optional<double> gain_margin_db;   // at phase crossovers with |L| < 1 (min), linear interpolation
  std::optional<double> phase_margin_deg; // at gain crossovers |L| = 1 (min)
  double min_circle_distance = 0.0;       // min_k |L_k + sigma| - r_m (>= 0: outside the circle)
  double min_circle_distance_f_hz = 0.0;
  double modulus_margin = 0.0;            // min_k |1 + L_k|
};
Margins loop_margins(const DesignGrid& g, double rho, double eta);
Margins loop_margins_of(const DesignGrid& g, const std::vector<cdouble>& loop);

}  // namespace scantwin::designer
