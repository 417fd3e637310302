# scenarios/regions_different_peaks.yaml — regions 2-3 dominated by the coarse-stage beam mode at 7.5 Hz.
#
# The paper-like stage of paper_x_axis.yaml with the coarse-stage cross beam's 7.5 Hz bending mode
# 2.5x stronger (1.5 N at the antinode instead of 0.6 N; mode shape cos(pi y / 1 m)). Regions 2 and 3
# (|y| = 0.15 m, transmission 0.89: 1.34 N) are dominated by the 7.5 Hz mode, regions 1 and 4
# (|y| = 0.45 m, transmission 0.16: 0.24 N, below the 0.35 N cogging force) still by the cogging line
# at v / pitch = 6.54 Hz. The region-averaged spectrum peaks at 7.5 Hz, so the designer puts the
# filter at 7.5 Hz (as in the paper, section 4) rather than on the cogging line.
# Everything not listed keeps the default of twin::default_scenario() (= paper_x_axis.yaml).
name: "regions_different_peaks"
seed: 20240613
control_rate_hz: 10000.0
disturbances:
  gravity_canceller:
    mode_force_amplitude_N: 1.5  # at the antinode, N (paper_x_axis: 0.6)
expect:
  run: {scans: 3, after_filter: 1, timeout_s: 240, repeat_disturbance: true}
  feasible: true
  filter_applied: true
  region_peaks_hz: {values: [6.54, 7.5, 7.5, 6.54], tolerance: 0.03}
  dominant_hz: {value: 7.5, tolerance: 0.03}
  filter_hz: {value: 7.5, tolerance: 0.03}
  rms:
    x: {max_ratio: 0.85}
  # Measured (2026-12-13, the same disturbance realization in every scan): x 125.8 -> 9.52 count
  # against eq. 29's 10.69: the prediction is 11.0 % pessimistic here. Not scan-to-scan scatter
  # (repeat_disturbance). Cause (verified 2026-12-13 on this scenario's twin; the default
  # scenario's case is frozen in tests/designer/test_prediction_vs_twin.cpp): over the second half
  # of every region eq. 29 matches the twin to 0.01 %; the whole deviation sits at the region
  # starts (region 3: -21 %). Eq. 29 maps each region's FFT, i.e. its periodic extension, so the
  # prediction's first seconds carry the transient of the wrap from the region's end to its start,
  # while the twin's filter runs on through the turn-around before the region (not in the record).
  # The strong 7.5 Hz lines of regions 2-3 make that transient larger than in paper_x_axis (4-6 %).
  # Hence 15 % rather than the 10 % that paper_x_axis meets.
  prediction_tolerance: 0.15
  margins_held: true
  rejected: {max: 0}
  samples_lost: 0
