// The twin's own safety check of a received filter set (`stage_sim serve`), made on the twin's
// own identified FRF before anything is applied. It evaluates the paper's conditions with the
// twin's realization of the filter (twin/margins.h for the circle and the interaction index).
//
// A set is accepted only if, for every axis that carries peak filters or a lead/lag:
//   1. the coefficients are finite and the filter is stable and a peak: 0 < eta < rho <= 1
//      (eq. 1; eta = 0 would put the poles on the imaginary axis), at most 16 filters;
//   1b. a lead/lag (issue 20): w_z, w_p finite and > 0, its kind as w_z vs w_p say, 1/10 <= w_p / w_z
//      <= 10, both corners inside the identified FRF band and below the Nyquist frequency;
//   2. omega lies inside the identified FRF band [2 pi f_0, 2 pi f_K-1] (where the check
//      below has data) and below the Nyquist frequency pi / Ts of the servo;
//   3. the loop L_l = P_ll C_l prod_i F_i [x lead/lag] (F realized as the twin's discrete sections,
//      twin/peak_filter_section.h) stays outside the gain/phase-margin circle (eqs. 14, 15,
//      20): |L_l + sigma| >= r_m at every FRF point (tolerance circle_tolerance r_m);
//   4. the generalized Gershgorin bands exclude -1 (eqs. 16, 17, 21): lambda_k |L_l,k| <
//      |1 + L_l,k| for f_c band[0] <= f_k < f_c band[1], f_c the first gain crossover of
//      |P_ll C_l| without filters, lambda_k the Perron root of M(P_k) (eq. 16).
//   5. the whole set is stable (an independent verdict; the margins above are tested at grid
//      points only and miss a peak that makes the loop encircle -1 from afar, twin/nyquist.h):
//      a. on the FRF: the generalized Nyquist count of det(I + P C F) / det(I + P C), all axes'
//         chains in series as realized, is 0, and per filtered axis the SISO count of
//         (1 + P_ll C_l F_l) / (1 + P_ll C_l) is 0; a count the grid cannot resolve (too coarse
//         near a sharp filter, or not reaching far enough beyond the filters) is a rejection;
//      b. on the twin's model (twin/stability.h): the discrete closed loop of plant (incl. the
//         delay), controller and the chains has spectral radius < 1 - spectral_margin.
//      Checked before 3 and 4: an unstable set is rejected for that reason.
//   0. (before all) it comes from a designer: on a DDS-Security bus the writing participant's
//      authenticated certificate subject (FilterSetMsg::sender, filled in by the bus, never the
//      set's own `designer` field) has CN=designer; a set from any other identity, or from a
//      participant that is not authenticated, is rejected. On an insecure bus (the explicit
//      --insecure opt-out) and the in-process bus nobody is authenticated and this is skipped.
// The result carries one line saying why a set was rejected.
#pragma once

#include <array>
#include <string>

#include "idl/messages.h"
#include "twin/frequency_response.h"
#include "twin/filter_chain.h"
#include "twin/margins.h"
#include "twin/nyquist.h"
#include "twin/stability.h"

namespace scantwin::twin {
struct Scenario;
}

namespace scantwin::stage_sim {

struct FilterSafetyOptions {
  twin::MarginSpec margins;  // of the circle condition (paper 4.2: 4 dB, 20 deg)
  std::array<double, 2> gershgorin_band = {0.5, 2.0};  // x f_c (paper 4.2)
  // Accepted shortfall of |L + sigma| below r_m, relative to r_m: the design uses the
  // continuous F of eq. 1, the twin runs its Tustin realization (differs ~ (w Ts)^2).
  double circle_tolerance = 1e-3;
  twin::NyquistOptions nyquist;  // the FRF count (5a)
  // 5b: accepted only if max |eig| < 1 - spectral_margin. Not a robustness margin (that is the
  // circle's job), a certainty margin: the radius of this ~90-state, non-normal matrix, computed
  // balanced, agrees between two assemblies of it to ~1e-11 (tests/twin/test_stability.cpp), far
  // inside 1e-7; and a loop whose slowest mode decays at less than spectral_margin / Ts = 1e-3 1/s
  // (time constant 17 min at 10 kHz) is not distinguishable from marginal on a real stage. A
  // narrow peak below the crossover (where the designer puts it) moves its closed-loop modes near
  // its zeros (decay ~rho omega); only above it do they keep the filter's own ~eta omega (eta 1e-3
  // at 2 Hz: 1.3e-2 1/s, still clear). scenarios/robust_controller.yaml's design, eta 2.5e-5 at
  // 6.5 Hz, runs at radius 0.99856 (its slowest mode is the controller's, at 190 Hz).
  double spectral_margin = 1e-7;
  void validate() const;  // throws std::invalid_argument
};

struct AxisCheck {
  bool filtered = false;
  double min_circle_distance = 0.0;  // min_k |L + sigma| - r_m (>= 0 holds)
  double min_circle_distance_f_hz = 0.0;
  double min_gershgorin_slack = 0.0;  // min_k |1 + L| - lambda |L| over the band (> 0 holds)
  double min_gershgorin_slack_f_hz = 0.0;
  double crossover_hz = 0.0;          // f_c without filter (0 if none)
  twin::WindingCount siso;            // 5a: (1 + P_ll C_l F_l) / (1 + P_ll C_l)
};

struct FilterCheckResult {
  bool accepted = false;
  std::string reason;  // one line when rejected
  std::array<AxisCheck, kNumAxes> axes;
  twin::WindingCount mimo;             // 5a: det(I + P C F) / det(I + P C), all axes (if any filter)
  bool model_checked = false;
  twin::ModelStability model;          // 5b: the closed loop with the set
  std::string figures() const;         // one line: the counts and the spectral radius
};

// Axis l's filter chain as the twin realizes it at Ts (twin/filter_chain.h): THE place where a
// section kind of the wire type (net::AxisFiltersMsg) becomes a realized section. The check's FRF
// (axis_filter_response) and its model (5b) both come from it, so a new kind changes only this.
// Throws std::invalid_argument for a section the twin cannot realize (checked before: 1, 2).
twin::FilterChain axis_filter_chain(const net::AxisFiltersMsg& axis, double control_period_s);
// F_l(e^{j w Ts}) of that chain (1 for no sections).
cdouble axis_filter_response(const net::AxisFiltersMsg& axis, double control_period_s, double w_rad_s);

// The role (certificate CN) whose filter sets the twin accepts (idl/security_policy.h topic_grants()).
inline constexpr const char* kFilterSenderRole = "designer";

// Why a set from `sender` is refused before its filters are looked at; empty when it may be checked.
std::string sender_rejection(const net::SampleSender& sender);
// "'<designer field>' (identity '<subject>')": who sent the set, for the twin's status lines.
std::string describe_sender(const net::FilterSetMsg& set);

// plant / controller: the twin's own FRF (same grid); control_period_s: Ts of the servo that
// realizes the filters (the scenario's control rate); model: the twin's scenario (its plant and
// controller, for 5b; its control period must be control_period_s). Throws std::invalid_argument
// only for inconsistent FRF data, model or options (the twin's mistake); a bad filter set is a
// rejection.
FilterCheckResult check_filter_set(const net::FilterSetMsg& set, const PlantFrf& plant,
                                   const ControllerFrf& controller, double control_period_s,
                                   const FilterSafetyOptions& options, const twin::Scenario& model);

}  // namespace scantwin::stage_sim
