# The short DDS scenario (short_scenario.yaml) with a strict probation (issue 19): the designer's x
# filter at the 6.5 Hz cogging line passes the twin's margin check and lowers x by ~85 %, but
# through the coupling it raises ty by ~13 % (eq. 29 predicts 5.49 -> 6.19 count). With at most
# +5 % (+0.1 count) allowed on any axis the twin reverts it after its first scan. Run with
# --repeat-disturbance so that the scans differ only by the filter.
#
# The loop is the well-damped one of scenarios/robust_controller.yaml (this story was measured on it:
# on the paper-like default loop the filter sits at 7.5 Hz and raises ty by only ~7 %).
name: dds_probation
seed: 4242
control_rate_hz: 10000
record_rate_hz: 2000
scan:
  regions: 4
  region_duration_s: 3.0
identification:
  period_s: 2.0
  skip_periods: 1
  measure_periods: 2
controller:  # the well-damped loop shape (scenarios/robust_controller.yaml), on every axis
  x: {dob_cutoff_hz: 6.0, lead_zero_hz: 7.5, lead_pole_hz: 120.0}
  y: {dob_cutoff_hz: 6.0, lead_zero_hz: 7.5, lead_pole_hz: 120.0}
  tz: {dob_cutoff_hz: 6.0, lead_zero_hz: 7.5, lead_pole_hz: 120.0}
  z: {dob_cutoff_hz: 6.0, lead_zero_hz: 7.5, lead_pole_hz: 120.0}
  tx: {dob_cutoff_hz: 6.0, lead_zero_hz: 7.5, lead_pole_hz: 120.0}
  ty: {dob_cutoff_hz: 6.0, lead_zero_hz: 7.5, lead_pole_hz: 120.0}
operation:
  probation:
    scans: 1
    max_rms_rise: 0.05
    rms_floor_count: 0.1
