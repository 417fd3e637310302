#include "twin/disturbance_schedule.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace scantwin::twin {

const std::vector<std::string>& scheduled_line_names() {
  static const std::vector<std::string> names = {"cogging", "beam_mode"};
  return names;
}

void validate_line_schedule(const std::vector<LineStep>& schedule, const std::string& key) {
  int last = 2;
  for (std::size_t i = 0; i < schedule.size(); ++i) {
    const LineStep& s = schedule[i];
    const std::string k = key + "[" + std::to_string(i) + "]";
    if (s.from_scan < last)
      throw std::invalid_argument(k + ".from_scan: must be >= 2 and not decreasing along the list (got " +
                                  std::to_string(s.from_scan) + ")");
    last = s.from_scan;
    const auto& names = scheduled_line_names();
    if (std::find(names.begin(), names.end(), s.line) == names.end())
      throw std::invalid_argument(k + ".line: must be cogging or beam_mode (got '" + s.line + "')");
    if (!std::isfinite(s.amplitude_N) || s.amplitude_N < 0.0)
      throw std::invalid_argument(k + ".amplitude_N: must be finite and >= 0 N");
  }
}

DisturbanceParams disturbances_for_scan(const DisturbanceParams& base, const std::vector<LineStep>& schedule,
                                        int scan_id) {
  DisturbanceParams d = base;
  for (const LineStep& s : schedule) {
    if (s.from_scan > scan_id) break;  // sorted by from_scan (validate_line_schedule)
    if (s.line == "cogging")
      d.cogging.amplitude_N = s.amplitude_N;
    else if (s.line == "beam_mode")
      d.gravity_canceller.mode_force_amplitude_N = s.amplitude_N;
    else
      throw std::logic_error("disturbances_for_scan: unknown line '" + s.line + "' (not validated)");
  }
  return d;
}

}  // namespace scantwin::twin
