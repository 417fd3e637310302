// Stability margins of a SISO loop L(j w_k) given as frequency response data, and the circle
// condition of paper section 3.2 (eqs. 14-15).
#pragma once

#include <complex>
#include <vector>

namespace scantwin::twin {

struct CircleCondition {
  double sigma = 0.0;   // centre (-sigma, 0), eq. (14)
  double radius = 0.0;  // r_m, eq. (15)
};
// g_m as a ratio (> 1), Phi_m in deg (0, 90); needs g_m cos(Phi_m) > 1 (else invalid_argument).
CircleCondition circle_condition(double gm_ratio, double pm_deg);
CircleCondition circle_condition_db(double gm_db, double pm_deg);

struct LoopMargins {
  std::vector<double> gain_crossovers_hz;   // |L| = 1 (log-log interpolation between points)
  std::vector<double> phase_crossovers_hz;  // Im L = 0 with Re L < 0 (linear interpolation)
  double crossover_hz = 0.0;        // first gain crossover (NaN if none)
  double gain_margin_db = 0.0;      // min over phase crossovers with |L| < 1 of -20 log10|L|
                                    // (+inf if none)
  double gain_margin_hz = 0.0;      // where it occurs (NaN if none)
  double lower_gain_margin_db = 0.0;  // max over crossovers with |L| > 1 of -20 log10|L| (<= 0,
                                      // -inf if none): gain reduction that destabilizes
  double phase_margin_deg = 0.0;    // min over gain crossovers of 180 + arg L (deg, in (-180,180];
                                    // NaN if |L| never crosses 1 on the grid)
  double phase_margin_hz = 0.0;
  double min_distance_to_minus1 = 0.0;  // min_k |1 + L_k| (= 1 / max |S|)
};

// f_hz strictly increasing, L same size >= 2. Throws std::invalid_argument otherwise.
LoopMargins loop_margins(const std::vector<double>& f_hz, const std::vector<std::complex<double>>& L);

// min_k (|L_k + sigma| - r_m): > 0 means the data stay outside the circle (eq. 20 satisfied).
double circle_distance(const std::vector<std::complex<double>>& L, const CircleCondition& c);

}  // namespace scantwin::twin
