# scenarios/unsafe_filter.yaml — an unsafe filter set published by another participant is rejected.
#
# The physics of paper_x_axis.yaml (defaults). `twin regress` (inject: rogue_filter) publishes, from
# its own participant on the run's domain (with the designer identity on a secure run), as soon as
# the twin's FRF is out, a filter set 900 from 'regress_rogue': an x peak at 80 Hz (rho 0.3,
# eta 0.02) that clears the gain/phase-margin circle (eq. 20) and the Gershgorin bands (eq. 21) at
# every FRF point but destabilizes the loop (two closed-loop poles outside the unit circle). The twin
# checks it on its own FRF and model and rejects it as unstable; no scan ever runs with it. The
# designer's own set is then accepted and applied as in paper_x_axis.
name: "unsafe_filter"
seed: 20240613
control_rate_hz: 10000.0
expect:
  run: {scans: 3, after_filter: 1, timeout_s: 240, repeat_disturbance: true, inject: rogue_filter}
  feasible: true
  filter_applied: true
  filter_hz: {value: 6.54, tolerance: 0.03}
  single_design: true
  rejected: {min: 1, max: 1, reason: "unstable"}
  rms:
    x: {max_ratio: 0.85}
  margins_held: true
  samples_lost: 0
