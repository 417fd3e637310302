# Short twin scenario for the multi-process DDS tests (tests/idl/fastdds, tests/system): the default paper-like stage and
# disturbances, with short scan regions and a short identification experiment so one run takes
# seconds. Everything not listed keeps the default of twin::default_scenario().
name: dds_short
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
