seed: 1
control_rate_hz: 10000
scan: {regions: 2, region_duration_s: 1.0}
operation:
  velocity_schedule:
    - {from_scan: 2, velocity_m_s: 0.2}
