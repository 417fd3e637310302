# A scenario with a key the twin's loader does not know (twin regress must exit 2 before running).
name: bad_twin_key
seed: 1
control_rate_hz: 10000.0
scan:
  velocity: 0.1
expect:
  feasible: true
