// Phase lead/lag compensator of a filter cascade (issue 20, beyond the paper's single peak filter):
//   F(s) = (1 + s / w_z) / (1 + s / w_p),   w_z, w_p in rad/s, > 0;
// gain 1 at DC, w_p / w_z at high frequency; phase lead (max at sqrt(w_z w_p)) where w_z < w_p, lag
// where w_z > w_p. The value from the designer (designer/core/filter_section.h, kind "lead") through
// filter.json and the filter set message (idl/messages.h AxisFiltersMsg::compensator) to the twin
// (twin/peak_filter_section.h realizes it).
#pragma once

#include <complex>
#include <cstdint>

namespace scantwin {

// Which of the two the sender means; must agree with w_z vs w_p (the twin's check says so when not).
enum class LeadLagKind : std::uint32_t { lead = 0, lag = 1 };

struct LeadLag {
  LeadLagKind kind = LeadLagKind::lead;
  double w_z_rad_s = 0.0;
  double w_p_rad_s = 0.0;
  // The kind its w_z and w_p give (w_z == w_p, F = 1, counts as a lead).
  static LeadLagKind kind_of(double w_z_rad_s, double w_p_rad_s) {
    return w_z_rad_s <= w_p_rad_s ? LeadLagKind::lead : LeadLagKind::lag;
  }
  static LeadLag of(double w_z_rad_s, double w_p_rad_s) { return {kind_of(w_z_rad_s, w_p_rad_s), w_z_rad_s, w_p_rad_s}; }
};

inline const char* to_string(LeadLagKind k) { return k == LeadLagKind::lead ? "lead" : "lag"; }

// Continuous F(j w) (w in rad/s).
inline std::complex<double> lead_lag_frf(double w_rad_s, const LeadLag& c) {
  return std::complex<double>(1.0, w_rad_s / c.w_z_rad_s) / std::complex<double>(1.0, w_rad_s / c.w_p_rad_s);
}

}  // namespace scantwin
