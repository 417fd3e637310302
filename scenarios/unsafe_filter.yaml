# scenarios/unsafe_filter.yaml — an unsafe filter set published by another participant is rejected.
#
# The physics of paper_x_axis.yaml (defaults). `twin regress` (inject: rogue_filter) publishes, from
# its own participant on the run's domain, as soon as the twin's FRF is out, a filter set 900 from
# 'regress_rogue': a full-depth wide peak (rho 1, eta 0.1, +20 dB) an octave below the x gain
# crossover, which pushes the loop into the gain/phase-margin circle (eq. 20). The twin checks it on
# its own FRF and rejects it with the reason; no scan ever runs with it. The designer's own set is
# then accepted and applied as in paper_x_axis.
name: "unsafe_filter"
seed: 20240613
control_rate_hz: 10000.0
expect:
  run: {scans: 3, after_filter: 1, timeout_s: 240, repeat_disturbance: true, inject: rogue_filter}
  feasible: true
  filter_applied: true
  filter_hz: {value: 6.54, tolerance: 0.03}
  single_design: true
  rejected: {min: 1, max: 1, reason: "circle"}
  rms:
    x: {max_ratio: 0.85}
  margins_held: true
  samples_lost: 0
