# A scenario whose expect: block has a misspelt key (twin regress must exit 2 naming it).
name: bad_expect_key
seed: 1
control_rate_hz: 10000.0
expect:
  feasible: true
  filter_hz: {value: 6.54, tolerence: 0.03}
