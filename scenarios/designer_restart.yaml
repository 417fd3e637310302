# scenarios/designer_restart.yaml — the designer is killed with SIGKILL mid-run and restarted.
#
# The physics of paper_x_axis.yaml (defaults). `twin regress` runs the designer under a supervisor
# (inject: designer_sigkill) that SIGKILLs it right after it has published its first filter set and
# restarts it 2 s later. The twin keeps scanning with the last accepted filter set (every scan after
# the first filtered one carries design 1), nothing is rejected, no error chunk is lost, and the
# restarted designer gets the FRF again from the TRANSIENT_LOCAL topic and does not redesign
# (only filtered scans arrive).
name: "designer_restart"
seed: 20240613
control_rate_hz: 10000.0
expect:
  # speed 10 (5.7 s per scan): the restarted designer must rejoin (DDS discovery, late-joining FRF)
  # while the twin is still scanning; at max speed the run could end first on a loaded machine.
  run: {scans: 6, after_filter: 4, timeout_s: 240, speed: "10", inject: designer_sigkill}
  feasible: true
  filter_applied: true
  filter_hz: {value: 6.54, tolerance: 0.03}
  single_design: true
  designer_restarts: 1
  rms:
    x: {max_ratio: 0.85}
  margins_held: true
  rejected: {max: 0}
  samples_lost: 0
