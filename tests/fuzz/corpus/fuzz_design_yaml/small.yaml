gm_db: 6
peak_band_hz: [2, 20]
global_seed: false
ccp_max_iterations: 50
