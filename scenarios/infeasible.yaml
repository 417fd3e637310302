# scenarios/infeasible.yaml — no peak filter can meet the constraints: the designer says so and the
# twin keeps its loop unchanged.
#
# The physics of paper_x_axis.yaml (defaults); the design asks for g_m = 10 dB and Phi_m = 60 deg.
# The fixed x loop (30 Hz crossover, PI + lead + DOB) has about 37 deg phase margin, so it already
# lies inside that margin circle (eqs. 14-15) between ~9 and ~66 Hz: no peak filter F (which only adds
# gain and phase lag around its frequency) can bring it out, eq. 20 cannot hold at any alpha. The
# designer reports the design infeasible on the status topic (with the violated frequency range)
# and publishes no filter set; every scan of the twin runs without a filter.
name: "infeasible"
seed: 20240613
control_rate_hz: 10000.0
design:  # design.yaml settings for `designer serve` (data-formats.md)
  gm_db: 10.0   # g_m, dB (paper: 4)
  pm_deg: 60.0  # Phi_m, degrees (paper: 20)
expect:
  run: {scans: 5, after_filter: 0, timeout_s: 240, speed: "10"}  # 5.7 s per scan: the design (~10 s) ends before the run
  feasible: false
  filter_applied: false
  dominant_hz: {value: 6.54, tolerance: 0.03}
  rejected: {max: 0}
  samples_lost: 0
