// Stability margins of a loop given as frequency response data: the required margins (MarginSpec),
// the circle condition of paper section 3.2 (eqs. 14-15), the interaction index of the generalized
// Gershgorin condition (eqs. 16-17), and the measured margins of a SISO loop L(j w_k).
#pragma once

#include <complex>
#include <optional>
#include <vector>

#include "twin/frequency_response.h"

namespace scantwin::twin {

// The gain and phase margins a loop must keep (paper section 4.2 defaults); the designer designs to
// them and the twin checks a received filter set against them.
struct MarginSpec {
  double gm_db = 4.0;    // gain margin g_m, dB
  double pm_deg = 20.0;  // phase margin Phi_m, degrees
};

struct CircleCondition {
  double sigma = 0.0;   // centre (-sigma, 0), eq. (14)
  double radius = 0.0;  // r_m, eq. (15)
};
// The circle through -1/g_m and e^{j(Phi_m - 180 deg)}: gm_db > 0 and pm_deg in (0, 90) with
// g_m cos(Phi_m) > 1, g_m = 10^(gm_db / 20) (else std::invalid_argument).
CircleCondition circle_condition(const MarginSpec& margins);
// The same with g_m as a ratio (> 1).
CircleCondition circle_condition_from_ratio(double gm_ratio, double pm_deg);

// Eq. 16: M(l, m) = |P_lm / P_mm| for l != m, 0 on the diagonal. Throws std::invalid_argument if
// some P_mm == 0.
Mat6 interaction_matrix(const Mat6c& P);
// Perron root (spectral radius) of a nonnegative matrix.
double perron_root(const Mat6& M);
// The interaction index lambda of eq. 16 at one FRF point: perron_root(interaction_matrix(P)).
double interaction_index(const Mat6c& P);
// First gain crossover of |L0| (the first k with |L0_k| >= 1 > |L0_k+1|), interpolated linearly in
// log|L0| vs log f: the f_c of eq. 21's band. nullopt if there is none on the grid.
std::optional<double> first_gain_crossover_hz(const std::vector<double>& freq_hz, const std::vector<double>& mag);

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
