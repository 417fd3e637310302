# scenarios/tight_margins.yaml — larger stability margins: the circle condition (eq. 20) binds.
#
# The physics of paper_x_axis.yaml with the well-damped loop of robust_controller.yaml (PM 52 deg;
# the default loop's 37 deg would leave only the beta bound, rho/eta = 2, inside a 35 deg circle);
# the design asks for g_m = 6 dB and Phi_m = 35 deg
# instead of the paper's 4 dB / 20 deg (section 4.2). The gain/phase-margin circle (eqs. 14-15) then
# grows until the loop with the filter touches it near 25 Hz (below the 30 Hz crossover, where the
# filter's phase lag is felt): the optimum has rho < 1 (offline: rho 0.70, eta 0.052, a 17 dB peak
# instead of rho = 1 on its bound in robust_controller) and a smaller x improvement (eq. 29: 69 -> 15 count
# instead of 69 -> 11). The twin checks every received set at the same 6 dB / 35 deg (operation.safety):
# the design sits on the circle, so this is the check at its tightest.
name: "tight_margins"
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
  gm_db: 6.0    # g_m, dB (paper: 4)
  pm_deg: 35.0  # Phi_m, degrees (paper: 20)
expect:
  run: {scans: 3, after_filter: 1, timeout_s: 240, repeat_disturbance: true}
  feasible: true
  filter_applied: true
  filter_hz: {value: 6.54, tolerance: 0.03}
  binding: circle
  margins_held: true
  rms:
    x: {max_ratio: 0.35}
  prediction_tolerance: 0.10
  rejected: {max: 0}
  samples_lost: 0
