#include "designer/core/options.h"

#include <cmath>
#include <functional>
#include <map>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "twin/axes.h"
#include "twin/format.h"

namespace scantwin::designer {

namespace {
std::string num(double v) { return format_g(v, 10); }
void require(bool ok, const std::string& what) { scantwin::require(ok, "design options", what); }
}  // namespace

void Options::validate() const {
  const double gm_db = margins.gm_db, pm_deg = margins.pm_deg;
  require(std::isfinite(gm_db) && gm_db > 0.0 && gm_db <= kMaxGmDb,
          "gm_db must be in (0, " + num(kMaxGmDb) + "] dB (got " + num(gm_db) + ")");
  require(std::isfinite(pm_deg) && pm_deg > 0.0 && pm_deg < 90.0,
          "pm_deg must be in (0, 90) degrees (got " + num(pm_deg) + ")");
  // The circle of eqs. 14-15 is finite only if g_m cos(Phi_m) > 1.
  const double gm = std::pow(10.0, gm_db / 20.0);
  require(gm * std::cos(pm_deg * M_PI / 180.0) > 1.0,
          "gm_db/pm_deg give no circle (eqs. 14-15 need g_m cos(Phi_m) > 1; got " +
              num(gm * std::cos(pm_deg * M_PI / 180.0)) + ")");
  require(std::isfinite(beta) && beta > 1.0, "beta must be > 1 (got " + num(beta) + ")");
  require(std::isfinite(rho_ini) && rho_ini > 0.0 && rho_ini <= 1.0, "rho_ini must be in (0, 1] (got " + num(rho_ini) + ")");
  require(std::isfinite(eta_ini) && eta_ini >= 0.0, "eta_ini must be >= 0 (got " + num(eta_ini) + ")");
  require(beta * eta_ini <= rho_ini, "the initial point must satisfy eq. 22: beta eta_ini <= rho_ini (got " +
                                         num(beta * eta_ini) + " > " + num(rho_ini) + ")");
  if (alpha_min) require(std::isfinite(*alpha_min) && *alpha_min > 0.0, "alpha_min must be > 0 (got " + num(*alpha_min) + ")");
  if (alpha_max) require(std::isfinite(*alpha_max) && *alpha_max > 0.0, "alpha_max must be > 0 (got " + num(*alpha_max) + ")");
  if (alpha_min && alpha_max)
    require(*alpha_max > *alpha_min, "alpha_max must be > alpha_min (got " + num(*alpha_max) + " <= " + num(*alpha_min) + ")");
  require(std::isfinite(alpha_stop_ratio) && alpha_stop_ratio > 1.0,
          "alpha_stop_ratio must be > 1 (got " + num(alpha_stop_ratio) + ")");
  require(max_bisection_steps >= 1 && max_bisection_steps <= kMaxBisectionSteps,
          "max_bisection_steps must be in [1, " + std::to_string(kMaxBisectionSteps) + "]");
  require(max_bracket_doublings >= 1 && max_bracket_doublings <= kMaxBracketDoublings,
          "max_bracket_doublings must be in [1, " + std::to_string(kMaxBracketDoublings) + "]");
  require(std::isfinite(gershgorin_band[0]) && std::isfinite(gershgorin_band[1]) && gershgorin_band[0] > 0.0 &&
              gershgorin_band[1] > gershgorin_band[0],
          "gershgorin_band must be [lo, hi] with 0 < lo < hi (got [" + num(gershgorin_band[0]) + ", " +
              num(gershgorin_band[1]) + "])");
  if (peak_band_hz)
    require(std::isfinite((*peak_band_hz)[0]) && std::isfinite((*peak_band_hz)[1]) && (*peak_band_hz)[0] > 0.0 &&
                (*peak_band_hz)[1] > (*peak_band_hz)[0],
            "peak_band_hz must be [lo, hi] Hz with 0 < lo < hi");
  require(std::isfinite(ccp_tol) && ccp_tol >= kMinCcpTol && ccp_tol < 1.0,
          "ccp_tol must be in [" + num(kMinCcpTol) + ", 1) (got " + num(ccp_tol) + ")");
  require(ccp_max_iterations >= 1 && ccp_max_iterations <= kMaxCcpIterations,
          "ccp_max_iterations must be in [1, " + std::to_string(kMaxCcpIterations) + "] (got " +
              std::to_string(ccp_max_iterations) + ")");
  require(std::isfinite(constraint_margin) && constraint_margin >= 0.0 && constraint_margin < 0.1,
          "constraint_margin must be in [0, 0.1)");
  require(std::isfinite(active_tol) && active_tol > 0.0 && active_tol < 1.0, "active_tol must be in (0, 1)");
  require(cascade.filters >= 0 && cascade.filters <= kMaxCascadeFilters,
          "filters must be in [1, " + std::to_string(kMaxCascadeFilters) + "] or auto (got " +
              std::to_string(cascade.filters) + ")");
  require(std::isfinite(cascade.omega_band) && cascade.omega_band > 0.0 && cascade.omega_band < 0.5,
          "omega_band must be in (0, 0.5) (got " + num(cascade.omega_band) + ")");
  require(std::isfinite(cascade.compensator_band[0]) && std::isfinite(cascade.compensator_band[1]) &&
              cascade.compensator_band[0] > 0.0 && cascade.compensator_band[1] > cascade.compensator_band[0],
          "compensator_band must be [lo, hi] with 0 < lo < hi (got [" + num(cascade.compensator_band[0]) + ", " +
              num(cascade.compensator_band[1]) + "])");
  require(std::isfinite(cascade.compensator_max_ratio) && cascade.compensator_max_ratio > 1.0 &&
              cascade.compensator_max_ratio <= 100.0,
          "compensator_max_ratio must be in (1, 100] (got " + num(cascade.compensator_max_ratio) + ")");
  require(cascade.max_sweeps >= 1 && cascade.max_sweeps <= 1000, "cascade_max_sweeps must be in [1, 1000]");
  require(std::isfinite(cascade.joint_min_gain) && cascade.joint_min_gain >= 0.0 && cascade.joint_min_gain < 1.0,
          "cascade_joint_min_gain must be in [0, 1) (got " + num(cascade.joint_min_gain) + ")");
  for (std::size_t i = 0; i < running.axes.size(); ++i) {
    require(running.axes[i] >= 0 && running.axes[i] < kNumAxes, "axes: axis index out of range");
    for (std::size_t j = 0; j < i; ++j) require(running.axes[j] != running.axes[i], "axes: an axis given twice");
  }
  if (running.cascade_gone_fraction)
    require(std::isfinite(*running.cascade_gone_fraction) && *running.cascade_gone_fraction > 0.0 &&
                *running.cascade_gone_fraction < 1.0,
            "cascade_gone_fraction must be in (0, 1) (got " + num(*running.cascade_gone_fraction) + ")");
  if (running.cascade_redesign_margin)
    require(std::isfinite(*running.cascade_redesign_margin) && *running.cascade_redesign_margin >= 0.0 &&
                *running.cascade_redesign_margin < 1.0,
            "cascade_redesign_margin must be in [0, 1) (got " + num(*running.cascade_redesign_margin) + ")");
  solver.validate();
}

}  // namespace scantwin::designer
