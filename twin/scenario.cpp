#include "twin/scenario.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace scantwin::twin {

DisturbanceParams Scenario::default_disturbances() {
  // Paper-like magnitudes (tuned so that the x error without peak filter is tens of count RMS with the
  // default controller, dominated by the 5-10 Hz band; see scenarios/paper_x_axis.yaml).
  DisturbanceParams d;
  d.cogging.amplitude_N = 0.35;        // x line ~60 count with |S P| ~ 160 count/N at 6.54 Hz
  d.cogging.pitch_m = 0.01529;         // 0.1 m/s / 15.29 mm = 6.540 Hz
  d.cogging.phase_rad = 0.0;
  d.gravity_canceller.band_force_rms_N = 0.2;
  d.gravity_canceller.mode_force_amplitude_N = 0.6;  // at the beam's antinode (y = 0)
  d.ground.broadband_force_rms_N = 0.05;
  d.ground.floor_modes = {{12.0, 0.02, 0.03}, {23.0, 0.03, 0.03}};
  d.sensor.noise_rms_count = Vec6::Constant(0.3);
  return d;
}

int Scenario::record_decimation() const {
  return static_cast<int>(std::lround(control_rate_hz / record_rate_hz));
}

void Scenario::validate() const {
  auto fail = [](const std::string& field, const std::string& what) {
    throw std::invalid_argument("scenario." + field + ": " + what);
  };
  if (!(std::isfinite(control_rate_hz) && control_rate_hz >= 100.0 && control_rate_hz <= 1e6))
    fail("control_rate_hz", "must be in [100, 1e6] Hz");
  if (!(std::isfinite(record_rate_hz) && record_rate_hz > 0.0 && record_rate_hz <= control_rate_hz))
    fail("record_rate_hz", "must be in (0, control_rate_hz]");
  const double ratio = control_rate_hz / record_rate_hz;
  if (std::abs(ratio - std::round(ratio)) > 1e-9 * ratio)
    fail("record_rate_hz", "control_rate_hz / record_rate_hz must be an integer");
  const double Ts = 1.0 / control_rate_hz;
  if (std::abs(plant.control_sample_period_s - Ts) > 1e-12 * Ts)
    fail("plant.control_sample_period_s", "must equal 1 / control_rate_hz");
  if (std::abs(controller.sample_period_s - Ts) > 1e-12 * Ts)
    fail("controller.sample_period_s", "must equal 1 / control_rate_hz");
  plant.validate();
  controller.validate();
  disturbances.validate();
  scan.validate();
  identification.validate();
  const double sub_rate = control_rate_hz / disturbances.update_decimation;
  if (!(disturbances.gravity_canceller.band_hi_hz < 0.45 * sub_rate))
    fail("disturbances.gravity_canceller.band_hi_hz", "must be below 0.45 x the disturbance sub-rate");
  if (identification.f_hi_hz >= 0.5 * control_rate_hz)
    fail("identification.f_hi_hz", "must be below the Nyquist frequency of the control rate");
  const double n_period = identification.period_s * control_rate_hz;
  if (std::abs(n_period - std::round(n_period)) > 1e-6)
    fail("identification.period_s", "must be an integer number of control samples");
  if (!(operation.safety.gm_db > 0.0 && operation.safety.gm_db <= 40.0))
    fail("operation.safety.gm_db", "must be in (0, 40] dB");
  if (!(operation.safety.pm_deg > 0.0 && operation.safety.pm_deg < 90.0))
    fail("operation.safety.pm_deg", "must be in (0, 90) deg");
  int last = 1;
  for (std::size_t i = 0; i < operation.velocity_schedule.size(); ++i) {
    const auto& st = operation.velocity_schedule[i];
    const std::string key = "operation.velocity_schedule[" + std::to_string(i) + "]";
    if (st.from_scan <= last) fail(key + ".from_scan", "must be >= 2 and increasing along the list");
    last = st.from_scan;
    ScanParams sp = scan;
    sp.velocity_m_s = st.velocity_m_s;
    try {
      sp.validate();
    } catch (const std::invalid_argument& e) {
      fail(key + ".velocity_m_s", e.what());
    }
  }
  validate_line_schedule(operation.line_schedule, "scenario.operation.line_schedule");
}

Scenario default_scenario() {
  Scenario s;
  s.plant = PlantParams::defaults();
  s.controller = default_controller_for(s.plant);
  s.disturbances = Scenario::default_disturbances();
  return s;
}

}  // namespace scantwin::twin
