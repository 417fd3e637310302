# scenarios/velocity_change.yaml — the scan velocity changes in the middle of the run, the cogging
# line moves, and the designer follows it while its first filter is still running.
#
# The stage of paper_x_axis.yaml with the well-damped loop of robust_controller.yaml, on which this
# story was measured (with the default loop, filter set 2 at 8.50 Hz meets the circle sooner, 8.5 Hz
# being closer to the crossover: 0.81 instead of 0.69 below). Scans 1-3 at 0.1 m/s: the motor's cogging force
# F = A sin(2 pi x / pitch) is seen at f = v / pitch = 0.1 / 0.01529 m = 6.54 Hz; the designer puts
# filter set 1 there. From scan 4 on the stage scans faster, at 0.13 m/s (operation.velocity_schedule):
# the line moves to 0.13 / 0.01529 = 8.50 Hz (omega 53.4 rad/s). Filter 1 (rho = 1: broad) still
# takes ~12 dB off it there, but the line is now ~10x its eq. 29 predicted amplitude: the designer
# sees it (redesign_line_factor 3), maps the filtered scan back to the unfiltered condition (eq. 29
# with filter 1 removed), designs filter set 2 at 8.50 Hz, and the twin checks and applies it
# between scans. (At 0.08 m/s the 5.23 Hz line and the 7.5 Hz coarse-stage beam mode are about
# equally large, so which one "the" peak is depends on the scan: not a clean test.) Paced at 10x real time (5.7 s per scan) so each design
# lands one or two scans after the data it was made from.
name: "velocity_change"
seed: 20240613
control_rate_hz: 10000.0
controller:  # the well-damped loop of robust_controller.yaml (DOB 6 Hz, lead 7.5 .. 120 Hz) on every axis
  x: {dob_cutoff_hz: 6.0, lead_zero_hz: 7.5, lead_pole_hz: 120.0}
  y: {dob_cutoff_hz: 6.0, lead_zero_hz: 7.5, lead_pole_hz: 120.0}
  tz: {dob_cutoff_hz: 6.0, lead_zero_hz: 7.5, lead_pole_hz: 120.0}
  z: {dob_cutoff_hz: 6.0, lead_zero_hz: 7.5, lead_pole_hz: 120.0}
  tx: {dob_cutoff_hz: 6.0, lead_zero_hz: 7.5, lead_pole_hz: 120.0}
  ty: {dob_cutoff_hz: 6.0, lead_zero_hz: 7.5, lead_pole_hz: 120.0}
scan:
  velocity_m_s: 0.1  # m/s for scans 1-3: cogging line at 6.54 Hz
operation:
  velocity_schedule:
    - {from_scan: 4, velocity_m_s: 0.13}  # m/s: cogging line at 8.50 Hz
expect:
  run: {scans: 9, after_filter: 6, timeout_s: 300, speed: "10"}
  feasible: true
  filter_applied: true
  dominant_hz: {value: 6.54, tolerance: 0.03}  # scans without a filter: all at 0.1 m/s
  filter_hz: {value: 6.54, tolerance: 0.03}    # filter set 1
  margins_held: true
  redesign:
    applied_designs: {min: 2}
    last_filter_hz: {value: 8.502, tolerance: 0.03}  # filter set 2 follows the line
    x_vs_scan: {scan: 4, max_ratio: 0.8}              # vs the first scan at 0.13 m/s (filter 1 mistuned); measured 0.69
  rejected: {max: 0}
  samples_lost: 0
