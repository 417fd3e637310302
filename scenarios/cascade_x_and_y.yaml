# scenarios/cascade_x_and_y.yaml — lines on x and y at once: the running designer designs a cascade on
# both axes and the twin checks the whole set on its FRF, the full MIMO loop included (issue 20,
# items 2-3; beyond the paper, which filtered x only).
#
# The well-damped loop of robust_controller.yaml. The x error holds the cogging line (6.54 Hz; the
# coarse-stage beam mode's x coupling is lowered to 0.2 so that it stays the one x line), the y error
# the coarse stage's 7.5 Hz beam mode (its y coupling raised from 0.1 to 1.0: the gravity canceller
# rides on the beam's bending and pushes the stage along y; regions 2 and 3, near the antinode).
# design.yaml's `axes: [x, y]` has `designer serve` design both.
name: "cascade_x_and_y"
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
    mode_coupling: [0.2, 1.0, 0.01, 0.3, 0.02, 0.02]  # per axis x y tz z tx ty, N/N or N m/N
design:
  axes: [x, y]
  filters: 2
expect:
  run: {scans: 4, after_filter: 2, timeout_s: 240, speed: "25", repeat_disturbance: true}
  feasible: true
  filter_applied: true
  rms:  # first filter change; measured 52.7 -> 6.51 (x), 67.3 -> 7.38 (y), eq. 29 7.21 and 7.75
    x: {max_ratio: 0.2}
    y: {max_ratio: 0.2}
  rejected: {max: 0}
  samples_lost: 0
  cascade:
    phases:
      - {scans: [1, 1], peaks_hz: {x: [], y: []}}
      - {scans: [2, 1000], peaks_hz: {x: [6.54, 11.68], y: [7.5]}, rms: {x: {max: 8.0}, y: {max: 9.0}}}
