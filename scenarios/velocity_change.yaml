# scenarios/velocity_change.yaml — a slower scan moves the cogging line, and the designer follows it.
#
# The paper-like stage of paper_x_axis.yaml scanned at 0.08 m/s instead of 0.1 m/s: the motor's
# cogging force F = A sin(2 pi x / pitch) is seen at f = v / pitch = 0.08 / 0.01529 m = 5.23 Hz
# (omega 32.9 rad/s) instead of 6.54 Hz. Same disturbance otherwise, same 12 s per region (0.96 m).
# The designer must find the line at its new frequency and put the filter there.
# (The velocity is a property of the scenario: the twin does not change it in the middle of a run.)
name: "velocity_change"
seed: 20240613
control_rate_hz: 10000.0
scan:
  velocity_m_s: 0.08  # m/s (paper_x_axis: 0.1): cogging line at 5.23 Hz
expect:
  run: {scans: 3, after_filter: 1, timeout_s: 240}
  feasible: true
  filter_applied: true
  dominant_hz: {value: 5.232, tolerance: 0.03}
  filter_hz: {value: 5.232, tolerance: 0.03}
  rms:
    x: {max_ratio: 0.85}
  prediction_tolerance: 0.10
  margins_held: true
  rejected: {max: 0}
  samples_lost: 0
