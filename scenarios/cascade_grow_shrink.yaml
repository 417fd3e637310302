# scenarios/cascade_grow_shrink.yaml — a line appears mid-run and disappears again: the running
# designer grows its cascade by a peak filter designed with the running one in the loop, then removes
# that peak when its line is gone (issue 20, item 3 on the running twin; beyond the paper).
#
# The well-damped loop of robust_controller.yaml, the design's default margins (4 dB / 20 deg). Scans
# 1-4: the x error holds the cogging line (6.54 Hz) and the 12 Hz floor mode; the designer puts two
# peaks there (6.54 and 11.68 Hz: filters 2). From scan 5 the coarse stage's cross beam rings at
# 15 Hz (operation.line_schedule: its beam mode, moved from 7.5 Hz to 15 Hz, gets 1 N): a new line.
# The running cascade sits on the circle condition near crossover (alpha was maximized), so no peak
# fits with it as it runs; the designer narrows the running peaks (same frequencies, same depth on
# their lines; 0.945 x (rho, eta) here, the narrowing its eq. 29 prediction on the running loop
# prefers, docs/designer-node.md) and designs the 15 Hz peak on that loop from the measured errors.
# From scan 14 the beam is quiet again (0 N): the 15 Hz peak has lost its line and is removed, and
# the two running peaks get back the widths of the set before the growth. Measured (golden): x 51.9
# count without filter; 6.47 with the two peaks; 20.5 when the line appears; 7.38 with three (8.54
# with the fixed 0.7 narrowing before); 6.47 again with two. Paced at 20x real time (2.9 s per scan): the growth takes ~6 s to design.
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
    - {from_scan: 14, line: beam_mode, amplitude_N: 0.0}  # ... and is gone again
design:
  filters: 2
expect:
  run: {scans: 20, after_filter: 17, timeout_s: 300, speed: "20", repeat_disturbance: true}
  feasible: true
  filter_applied: true
  rejected: {max: 0}
  samples_lost: 0
  cascade:
    phases:
      - {scans: [2, 4], peaks_hz: {x: [6.54, 11.68]}, rms: {x: {max: 8.0}}}
      - {scans: [5, 13], peaks_hz: {x: [6.54, 11.68, 15.0]}, rms: {x: {max: 10.0}}}
      - {scans: [14, 1000], peaks_hz: {x: [6.54, 11.68]}, rms: {x: {max: 8.0}}}
    events: {added: {min: 1}, removed: {min: 1}, redesigned: {max: 0}}
    max_applied_sets: 3
