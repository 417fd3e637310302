# scenarios/cascade_two_lines.yaml — two lines on x with the circle condition binding: a cascade of
# two peak filters and a lead/lag (issue 20, beyond the paper) against tight_margins' single filter.
#
# The physics, loop and margins of tight_margins.yaml (the well-damped loop, g_m 6 dB / Phi_m 35 deg
# for the design and the twin's check): the x error holds the cogging line (6.54 Hz, regions 1 and 4)
# and the coarse-stage beam mode (7.5 Hz, regions 2 and 3), and the single filter's circle condition
# binds near 25 Hz. Here the designer designs two peaks with tuned omega and one lead/lag jointly
# on eqs. 19-22 of the whole cascade (design.yaml keys filters, tune_omega, compensator); the twin
# checks and runs the whole cascade. Offline (the same scan): alpha 0.355 against the single
# filter's 0.119, eq. 29 x 69.3 -> 7.09 count against 14.98; the second peak (7.49 Hz) ends sharper
# than the FRF grid resolves and is not added, so the cascade is one tuned peak and the lead/lag.
name: "cascade_two_lines"
seed: 20240613
control_rate_hz: 10000.0
controller:  # the well-damped loop of robust_controller.yaml (DOB 6 Hz, lead 7.5 .. 120 Hz) on every axis
  x: {dob_cutoff_hz: 6.0, lead_zero_hz: 7.5, lead_pole_hz: 120.0}
  y: {dob_cutoff_hz: 6.0, lead_zero_hz: 7.5, lead_pole_hz: 120.0}
  tz: {dob_cutoff_hz: 6.0, lead_zero_hz: 7.5, lead_pole_hz: 120.0}
  z: {dob_cutoff_hz: 6.0, lead_zero_hz: 7.5, lead_pole_hz: 120.0}
  tx: {dob_cutoff_hz: 6.0, lead_zero_hz: 7.5, lead_pole_hz: 120.0}
  ty: {dob_cutoff_hz: 6.0, lead_zero_hz: 7.5, lead_pole_hz: 120.0}
operation:
  safety: {gm_db: 6.0, pm_deg: 35.0}  # the twin applies a filter set only if it keeps these margins too
design:  # design.yaml settings for `designer serve` (data-formats.md)
  gm_db: 6.0
  pm_deg: 35.0
  filters: 2          # two peak filters per axis (issue 20)
  tune_omega: true    # each peak's omega within +-5 % of its line
  compensator: true   # one lead/lag (1 + s/w_z) / (1 + s/w_p)
expect:
  run: {scans: 3, after_filter: 1, timeout_s: 240, repeat_disturbance: true}
  feasible: true
  filter_applied: true
  # no margins_held: twin regress evaluates eqs. 20-21 on the set's first peak filter alone (without
  # the lead/lag that buys its phase back: eq. 20 g_max 0.25 there); the twin itself checked the whole
  # cascade on its FRF and accepted it (rejected: 0 below)
  rms:
    x: {max_after: 10.0}  # tight_margins' single filter: 14.5 count (golden); offline on this scan the
                          # cascade (peak tuned to 6.87 Hz + lead/lag 6.3 .. 11 Hz) ran 6.52, eq. 29 7.09
  rejected: {max: 0}
  samples_lost: 0
