# scenarios/strong_ground_vibration.yaml — strong ground vibration and coarse-stage band noise.
#
# The paper-like stage of paper_x_axis.yaml on a poor floor: broadband ground force 0.3 N (50 Hz
# low-pass; paper_x_axis 0.05 N), the 12 Hz floor mode 0.4 N and the 23 Hz one 0.1 N (0.03 N each),
# and 3x the coarse-stage 5-10 Hz band force through the gravity canceller (0.6 N RMS instead of 0.2).
# The x error doubles (~130 count), most of it broadband. The cogging line at 6.54 Hz is still the
# highest peak, so the designer puts the filter there; it removes the line but not the broadband
# part (eq. 29: 128 -> 41 count, against 69 -> 11 in robust_controller), and y, which sees the ground
# with full coupling but no cogging, does not change.
# It runs the well-damped loop of robust_controller.yaml, on which these figures were set (the
# default loop's 8 Hz DOB holds the x error under the poor floor to ~95 count instead).
name: "strong_ground_vibration"
seed: 20240613
control_rate_hz: 10000.0
controller:  # the well-damped loop of robust_controller.yaml (DOB 6 Hz, lead 7.5 .. 120 Hz) on every axis
  x: {dob_cutoff_hz: 6.0, lead_zero_hz: 7.5, lead_pole_hz: 120.0}
  y: {dob_cutoff_hz: 6.0, lead_zero_hz: 7.5, lead_pole_hz: 120.0}
  tz: {dob_cutoff_hz: 6.0, lead_zero_hz: 7.5, lead_pole_hz: 120.0}
  z: {dob_cutoff_hz: 6.0, lead_zero_hz: 7.5, lead_pole_hz: 120.0}
  tx: {dob_cutoff_hz: 6.0, lead_zero_hz: 7.5, lead_pole_hz: 120.0}
  ty: {dob_cutoff_hz: 6.0, lead_zero_hz: 7.5, lead_pole_hz: 120.0}
disturbances:
  gravity_canceller:
    band_force_rms_N: 0.6  # RMS of the 5-10 Hz band force, N (paper_x_axis: 0.2)
  ground:
    broadband_force_rms_N: 0.3  # N (paper_x_axis: 0.05)
    floor_modes:  # resonators driven by white noise
      - freq_hz: 12.0  # Hz
        damping: 0.02  # zeta
        force_rms_N: 0.4  # N (paper_x_axis: 0.03)
      - freq_hz: 23.0  # Hz
        damping: 0.03  # zeta
        force_rms_N: 0.1  # N (paper_x_axis: 0.03)
expect:
  # Same disturbance realization in every scan: before/after then differ only by the filter. With a new
  # realization per scan, y (ratio bound 1.05) scattered by +-7 % with which scans fell before/after.
  run: {scans: 3, after_filter: 1, timeout_s: 240, repeat_disturbance: true}
  feasible: true
  filter_applied: true
  filter_hz: {value: 6.54, tolerance: 0.03}
  rms:
    x: {min_before: 100, max_ratio: 0.45, max_after: 60}  # the broadband part stays
    y: {min_before: 80, max_ratio: 1.05}
  prediction_tolerance: 0.10
  margins_held: true
  rejected: {max: 0}
  samples_lost: 0
