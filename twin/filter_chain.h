// One axis' filter chain as the twin realizes it, kind-agnostic: every section (a peak filter of
// eq. 1 today; a lead/lag or another kind tomorrow) is a SISO discrete state space in DELTA form,
//   x[k+1] = x[k] + Delta x[k] + b u[k],   y[k] = c x[k] + d u[k]   (A = I + Delta, period Ts),
// the form twin/peak_filter_section.h runs. Delta keeps the poles near z = 1 exact (a 6.5 Hz peak at
// 10 kHz has |pole| ~ 0.99995: A itself would lose those digits), and everything the twin's stability
// verdict needs follows from it without knowing the kind: the realized FRF F(e^{j w Ts}), the state
// space for the closed-loop model, and the poles (where and how sharply the response turns).
// A new section kind needs only its realization as a FilterSectionModel (stage_sim's
// axis_filter_chain() maps the wire's sections to them).
#pragma once

#include <Eigen/Dense>
#include <vector>

#include "twin/frequency_response.h"
#include "twin/lead_lag.h"
#include "twin/lti.h"
#include "twin/peak_filter.h"

namespace scantwin::twin {

struct FilterSectionModel {
  Eigen::MatrixXd delta;  // A - I (n x n)
  Eigen::VectorXd b;      // n
  Eigen::RowVectorXd c;   // n
  double d = 1.0;         // feedthrough
  // Realized FRF c ((z - 1) I - Delta)^-1 b + d at z = e^{j w Ts}, z - 1 without cancellation.
  cdouble frf(double w_rad_s, double Ts_s) const;
  // Throws std::invalid_argument: sizes consistent, every entry finite.
  void validate() const;
};

// In series, first section first (the order does not change the FRF; it does the state space's
// numbering). Empty: F = 1.
using FilterChain = std::vector<FilterSectionModel>;

// Eq. 1 under Tustin prewarped at omega, the coefficients of twin::PeakFilterSection (F = 1 + G).
// Throws std::invalid_argument as validate_peak_filter.
FilterSectionModel peak_filter_section_model(const PeakFilter& p, double Ts_s);
// A cascade's lead/lag (twin/lead_lag.h) as twin::PeakFilterSection runs it: one state (its second
// state is never driven and never read), Tustin prewarped at sqrt(w_z w_p). Throws as validate_lead_lag.
FilterSectionModel lead_lag_section_model(const LeadLag& c, double Ts_s);

cdouble filter_chain_frf(const FilterChain& chain, double w_rad_s, double Ts_s);

// The chain as one discrete state space (1 input, 1 output, A = I + Delta blockwise); F = 1 with no
// state for an empty chain.
DiscreteStateSpace filter_chain_state_space(const FilterChain& chain, double Ts_s);

// Where a section's response turns fastest: per pole lambda = 1 + mu of the chain, its angle
// w = |arg lambda| / Ts (rad/s) and its distance to the unit circle as a decay rate
// width = -ln|lambda| / Ts (1/s; the analog pole's distance to the imaginary axis, eta omega for a
// peak). Across +-width around w the phase and gain of F change by O(1); a sampling that resolves
// F must step well below width there. A pole on or outside the unit circle gives width <= 0.
struct FilterFeature {
  double w_rad_s = 0.0;
  double width_rad_s = 0.0;
};
std::vector<FilterFeature> filter_chain_features(const FilterChain& chain, double Ts_s);

}  // namespace scantwin::twin
