# scenarios/robust_controller.yaml — the default stage with a well-damped loop: no stability
# condition binds, the peak filter goes to its bound rho = 1.
#
# The physics of paper_x_axis.yaml (defaults); only the controller's loop shape on every axis is the
# well-damped tuning of earlier ScanTwin versions: DOB Q cut-off f_c/5 = 6 Hz (paper_x_axis: 8 Hz)
# and phase lead f_c/4 .. 4 f_c = 7.5 .. 120 Hz (paper_x_axis: 12 .. 75 Hz), +62 deg of lead at the
# 30 Hz crossover. The x loop then has GM 21 dB and PM 52 deg, far outside the design's 4 dB / 20 deg
# circle: the filter's phase lag never reaches it, and the design ends on the parameter bound
# rho = 1 with eq. 19 (offline: rho 1, eta 2.5e-5, a 92 dB peak, eq. 19 and rho <= 1 active; the
# circle stays 0.15 away at 34 Hz). That is a filter no engineer would leave on a stage (a near-pure
# integrator at 6.54 Hz); the paper's stage (paper_x_axis.yaml) has its optimum on the circle.
name: "robust_controller"
seed: 20240613
control_rate_hz: 10000.0
controller:  # the well-damped loop shape (twin/controller.h), on every axis
  x: {dob_cutoff_hz: 6.0, lead_zero_hz: 7.5, lead_pole_hz: 120.0}
  y: {dob_cutoff_hz: 6.0, lead_zero_hz: 7.5, lead_pole_hz: 120.0}
  tz: {dob_cutoff_hz: 6.0, lead_zero_hz: 7.5, lead_pole_hz: 120.0}
  z: {dob_cutoff_hz: 6.0, lead_zero_hz: 7.5, lead_pole_hz: 120.0}
  tx: {dob_cutoff_hz: 6.0, lead_zero_hz: 7.5, lead_pole_hz: 120.0}
  ty: {dob_cutoff_hz: 6.0, lead_zero_hz: 7.5, lead_pole_hz: 120.0}
# Physical expectations: the cogging line at 6.54 Hz dominates the x error and gets the filter; x RMS
# drops by far more than 15 % and agrees with eq. 29 within 10 %; eqs. 20-21 hold with the filter.
expect:
  run: {scans: 3, after_filter: 1, timeout_s: 240, repeat_disturbance: true}
  feasible: true
  filter_applied: true
  dominant_hz: {value: 6.54, tolerance: 0.03}
  filter_hz: {value: 6.54, tolerance: 0.03}
  filter_near_dominant: 0.10
  rms:
    x: {max_ratio: 0.85, min_before: 50}
  prediction_tolerance: 0.10
  margins_held: true
  rejected: {max: 0}
  samples_lost: 0
