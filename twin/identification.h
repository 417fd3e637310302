// FRF identification experiment on the twin (what an FRF analyser does on the real machine), and the
// frequency-domain estimator behind it.
//
// Experiment: in closed loop (the diagonal controller C running, stage at rest at the start of
// region 1), each of the six plant inputs j is excited in turn with a random-phase multisine added
// to the controller output: u = C e + r_j. The excited lines are FFT bins k / T_p (T_p = period_s)
// chosen as the bins nearest to the points of the log FRF grid (every bin at the low end where the
// grid is denser than 1 / T_p), so the power is spread like the grid's points. After skip_periods
// transient periods, measure_periods full periods of the plant input command u (N, N m) and of the
// measured output y (count, with sensor noise and quantization) are recorded.
//
// Estimator (MIMO, robust to feedback): per excited line, with the period-averaged spectra of the
// six experiments as columns, U = [u^(1) ... u^(6)], Y = [y^(1) ... y^(6)] (6 x 6),
//   P_hat = Y U^-1.
// u is the measured total input, so the feedback path (u depends on the noise) is handled exactly
// as long as the periodic part dominates; the averaging over periods removes the non-periodic part.
// Noise estimate: P_p = Y_p U_p^-1 per period p; sigma^2 = var_p(P_p) / M (variance of the mean);
// reported as the coherence-like SNR measure gamma^2 = |P_hat|^2 / (|P_hat|^2 + sigma^2) in [0, 1]
// (for a SISO H1 estimate with output noise gamma^2 = SNR / (1 + SNR), the same relation).
// Onto the FRF grid: log|P| and the unwrapped phase are interpolated linearly in log f between the
// excited lines (exact for power laws such as the rigid body's 1/f^2); gamma^2 linearly.
//
// Sign convention (pinned by a test): DFT X_k = sum_n x_n e^{-j 2 pi k n / N} (FFTW forward), so a
// sine through gain G e^{j theta} (e^{+j w t} convention, H(j w)) is estimated as G e^{+j theta}.
#pragma once

#include <Eigen/Dense>
#include <cstdint>
#include <random>
#include <vector>

#include "twin/frequency_response.h"

namespace scantwin::twin {

struct Scenario;  // twin/scenario.h

struct IdentificationParams {
  double f_lo_hz = 1.0;      // FRF grid (paper 4.2: 1000 log points, 1 - 500 Hz)
  double f_hi_hz = 500.0;
  int grid_points = 1000;
  double period_s = 5.0;     // multisine period T_p: line spacing 1 / T_p = 0.2 Hz
  int skip_periods = 1;      // transient periods discarded
  int measure_periods = 4;   // averaged periods (>= 2: the noise estimate needs the spread)
  // Excitation RMS per input of the flat multisine (N for x, y, z; N m for tz, tx, ty).
  Vec6 excitation_rms = (Vec6() << 60.0, 40.0, 30.0, 40.0, 15.0, 20.0).finished();
  // Low-frequency boost: line amplitude x max(1, (boost_corner_hz / f)^2). In closed loop the
  // measured input u = S_i r - T_i d is dominated by the controller's answer to the disturbance
  // where |S_i| is small (below the crossover); boosting the lines there restores the SNR of u
  // (the net plant input S_i r stays small). 0 = flat.
  double boost_corner_hz = 10.0;
  void validate() const;
};

// Excited FFT bins (indices k, line k / period_s) for the grid f_hz, as described above.
std::vector<int> multisine_bins(const std::vector<double>& f_hz, double period_s);

// One period of a random-phase multisine on `bins` with RMS `rms` (before the boost), n samples
// (period n Ts = period_s). Line k has amplitude rms sqrt(2 / L) max(1, (boost_corner_hz / f_k)^2),
// f_k = k / period_s. Phases uniform in [0, 2 pi) from `rng`.
std::vector<double> multisine_period(const std::vector<int>& bins, int n, double rms, std::mt19937_64& rng,
                                     double period_s = 1.0, double boost_corner_hz = 0.0);

// Raw estimate on the excited lines.
struct LineFrf {
  std::vector<double> freq_hz;     // k / T_p
  std::vector<Mat6c> P;            // Y U^-1
  std::vector<Mat6> coherence;     // gamma^2, see above
  std::vector<double> cond_U;      // 2-norm condition number of U per line (diagnostic)
};

// u[j], y[j]: experiment j's records (6 x (M n) samples: M whole periods of n samples each, already
// without the transient). Needs six experiments, M >= 2. Uses FFTW (r2c, length n).
LineFrf estimate_frf_on_lines(const std::vector<Eigen::MatrixXd>& u, const std::vector<Eigen::MatrixXd>& y,
                              int samples_per_period, double sample_rate_hz, const std::vector<int>& bins);

// Interpolates the line estimate onto f_hz (must lie within the excited range).
PlantFrf interpolate_frf(const LineFrf& lines, const std::vector<double>& f_hz);

struct IdentificationResult {
  PlantFrf measured;    // on the log grid, with coherence
  LineFrf lines;        // on the excited lines
  double simulated_s = 0.0;
  double wall_s = 0.0;
};

// Runs the six closed-loop experiments on the twin of `scenario` (no peak filter) and estimates P.
IdentificationResult identify_plant(const Scenario& scenario);

// The ground truth on the same grid: FRF of the exact ZOH-discretized plant incl. delay,
// P(e^{j w Ts}) — what the digital controller sees and what the experiment measures.
PlantFrf analytic_discrete_frf(const Scenario& scenario, const std::vector<double>& f_hz);

}  // namespace scantwin::twin
