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
#include "twin/margins.h"

namespace scantwin::stage_sim {

struct FilterSafetyOptions {
  twin::MarginSpec margins;  // of the circle condition (paper 4.2: 4 dB, 20 deg)
  std::array<double, 2> gershgorin_band = {0.5, 2.0};  // x f_c (paper 4.2)
  // Accepted shortfall of |L + sigma| below r_m, relative to r_m: the design uses the
  // continuous F of eq. 1, the twin runs its Tustin realization (differs ~ (w Ts)^2).
  double circle_tolerance = 1e-3;
  void validate() const;  // throws std::invalid_argument
};

struct AxisCheck {
  bool filtered = false;
  double min_circle_distance = 0.0;  // min_k |L + sigma| - r_m (>= 0 holds)
  double min_circle_distance_f_hz = 0.0;
  double min_gershgorin_slack = 0.0;  // min_k |1 + L| - lambda |L| over the band (> 0 holds)
  double min_gershgorin_slack_f_hz = 0.0;
  double crossover_hz = 0.0;          // f_c without filter (0 if none)
};

struct FilterCheckResult {
  bool accepted = false;
  std::string reason;  // one line when rejected
  std::array<AxisCheck, kNumAxes> axes;
};

// The role (certificate CN) whose filter sets the twin accepts (idl/security_policy.h topic_grants()).
inline constexpr const char* kFilterSenderRole = "designer";

// Why a set from `sender` is refused before its filters are looked at; empty when it may be checked.
std::string sender_rejection(const net::SampleSender& sender);
// "'<designer field>' (identity '<subject>')": who sent the set, for the twin's status lines.
std::string describe_sender(const net::FilterSetMsg& set);

// plant / controller: the twin's own FRF (same grid); control_period_s: Ts of the servo that
// realizes the filters (the scenario's control rate). Throws std::invalid_argument only for
// inconsistent FRF data or options (the twin's mistake); a bad filter set is a rejection.
FilterCheckResult check_filter_set(const net::FilterSetMsg& set, const PlantFrf& plant,
                                   const ControllerFrf& controller, double control_period_s,
                                   const FilterSafetyOptions& options);

}  // namespace scantwin::stage_sim
