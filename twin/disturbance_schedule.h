// Disturbance lines that appear or disappear during a run (scenario key operation.line_schedule;
// issue 20's scenarios, where the running designer must grow and shrink its cascade of peak
// filters). The lines are the twin's own sources (twin/disturbances.h): the motor's cogging line
// (cogging.amplitude_N, at v / pitch) and the coarse stage's beam mode
// (gravity_canceller.mode_force_amplitude_N, at mode_freq_hz). From scan `from_scan` on, the named
// line has the given force amplitude: 0 N removes it, a positive value makes it appear (e.g. the
// coarse stage starts a move that keeps its cross beam ringing). Pure data, no I/O.
#pragma once

#include <string>
#include <vector>

#include "twin/disturbances.h"

namespace scantwin::twin {

struct LineStep {
  int from_scan = 2;              // first scan id (1-based) with this amplitude
  std::string line;               // "cogging" | "beam_mode" (required)
  double amplitude_N = 0.0;       // force amplitude from that scan on, N (0: the line is gone)
};

// The names a LineStep may carry, in the order of the message of an unknown one.
const std::vector<std::string>& scheduled_line_names();

// Throws std::invalid_argument naming `key` + "[i].field": from_scan >= 2 and not decreasing along
// the list, a known line, amplitude finite and >= 0.
void validate_line_schedule(const std::vector<LineStep>& schedule, const std::string& key);

// The disturbances of scan `scan_id`: `base` with every step whose from_scan <= scan_id applied in
// list order (so the last one of a line wins).
DisturbanceParams disturbances_for_scan(const DisturbanceParams& base, const std::vector<LineStep>& schedule,
                                        int scan_id);

}  // namespace scantwin::twin
