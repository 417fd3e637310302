# scenarios/cascade_grow_shrink.yaml — a line appears mid-run and disappears again: the running
# designer grows its cascade by a peak filter designed with the running one in the loop, then removes
# that peak when its line is gone (issue 20, item 3 on the running twin; beyond the paper).
#
# The well-damped loop of robust_controller.yaml. Scans 1-3: the x error holds the cogging line
# (6.54 Hz); the designer puts one peak there. From scan 4 the coarse stage's cross beam rings at
# 15 Hz (operation.line_schedule: its beam mode, moved from 7.5 Hz to 15 Hz, gets 1 N): a new line
# the running filter does not cover. From scan 8 it is quiet again (0 N): the 15 Hz filter has
# lost its line.
name: "cascade_grow_shrink"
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
    mode_freq_hz: 15.0           # the beam mode, Hz (a stiffer cross beam than paper_x_axis')
    mode_force_amplitude_N: 0.0  # quiet until scan 4 (line_schedule)
operation:
  line_schedule:
    - {from_scan: 5, line: beam_mode, amplitude_N: 1.0}  # N at the antinode: the 15 Hz line appears
    - {from_scan: 12, line: beam_mode, amplitude_N: 0.0}  # ... and is gone again
design:
  filters: 2
expect:
  run: {scans: 18, after_filter: 15, timeout_s: 300, speed: "20", repeat_disturbance: true}
  feasible: true
  filter_applied: true
  rejected: {max: 0}
  samples_lost: 0
  cascade:
    phases:
      - {scans: [2, 4], peaks_hz: {x: [6.54, 11.68]}, rms: {x: {max: 8.0}}}
      - {scans: [5, 11], peaks_hz: {x: [6.54, 11.68, 15.0]}, rms: {x: {max: 10.0}}}
      - {scans: [12, 1000], peaks_hz: {x: [6.54, 11.68]}, rms: {x: {max: 8.0}}}
    events: {added: {min: 1}, removed: {min: 1}, redesigned: {max: 0}}
    max_applied_sets: 3
