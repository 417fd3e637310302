# A scenario whose design: block has a key design.yaml does not know (twin regress must exit 2).
name: bad_design_key
seed: 1
control_rate_hz: 10000.0
design:
  gm_db: 6.0
  phase_margin: 30.0
expect:
  feasible: true
