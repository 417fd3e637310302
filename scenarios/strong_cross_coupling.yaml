# scenarios/strong_cross_coupling.yaml — strong x-y-z cross-coupling: the Gershgorin condition (eq. 21) binds.
#
# The physics of paper_x_axis.yaml with the well-damped loop of robust_controller.yaml (with the
# default loop's 37 deg phase margin this crosstalk already breaks eq. 21 without any filter, 15-29 Hz)
# except the sensor crosstalk between x, y and z: 0.5 count/count
# between x and y and 0.35 between x and z (paper_x_axis: <= 0.012), e.g. a misaligned or rotated
# encoder head. The interaction index lambda (Perron root of eq. 16's |P_lm / P_mm|) becomes large
# in the Gershgorin band [0.5 f_c, 2 f_c] around the x crossover, and the generalized Gershgorin band
# (eqs. 16-17, 21) limits the peak filter before the margin circle does: offline the global optimum
# (tests/data/strong_cross_coupling/brute_force.py) has eq. 21 active near 15 Hz and eq. 19 at 7.5 Hz,
# rho 0.34, eta 0.11 (peak gain 3.1), alpha 0.0438 1/count; the designer reaches 0.984 of it (rho 0.375,
# eta 0.138), a much smaller x improvement than paper_x_axis (eq. 29: 82 -> 33 count). The paper's single
# bisection from (0.01, 0.001) stops at a local optimum here (rho 0.51, eta 0.23, 0.89 alpha*, eq. 29
# 35 count); the designer's plane scan and second bisection (designer/core/design.h) get past it.
name: "strong_cross_coupling"
seed: 20240613
control_rate_hz: 10000.0
controller:  # the well-damped loop of robust_controller.yaml (DOB 6 Hz, lead 7.5 .. 120 Hz) on every axis
  x: {dob_cutoff_hz: 6.0, lead_zero_hz: 7.5, lead_pole_hz: 120.0}
  y: {dob_cutoff_hz: 6.0, lead_zero_hz: 7.5, lead_pole_hz: 120.0}
  tz: {dob_cutoff_hz: 6.0, lead_zero_hz: 7.5, lead_pole_hz: 120.0}
  z: {dob_cutoff_hz: 6.0, lead_zero_hz: 7.5, lead_pole_hz: 120.0}
  tx: {dob_cutoff_hz: 6.0, lead_zero_hz: 7.5, lead_pole_hz: 120.0}
  ty: {dob_cutoff_hz: 6.0, lead_zero_hz: 7.5, lead_pole_hz: 120.0}
plant:
  sensor_crosstalk:  # count per count, rows = outputs (x y tz z tx ty)
    - [1.0, 0.5, 0.35, 0.0, 0.0, 0.0]
    - [0.5, 1.0, 0.007, 0.0, 0.0, 0.0]
    - [0.35, -0.012, 1.0, 0.0, 0.0, 0.0]
    - [0.0, 0.0, 0.0, 1.0, 0.009, -0.011]
    - [0.0, 0.005, 0.0, 0.015, 1.0, -0.005]
    - [-0.007, 0.0, 0.0, 0.006, 0.008, 1.0]
expect:
  run: {scans: 3, after_filter: 1, timeout_s: 240, repeat_disturbance: true}
  feasible: true
  filter_applied: true
  filter_hz: {value: 6.54, tolerance: 0.03}
  binding: gershgorin
  margins_held: true
  rms:
    x: {max_ratio: 0.6}
  prediction_tolerance: 0.10
  rejected: {max: 0}
  samples_lost: 0
