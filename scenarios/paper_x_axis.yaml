# scenarios/paper_x_axis.yaml — the default ScanTwin scenario (paper: Mae et al., sections 2 and 4).
#
# A 6-DOF FPD fine stage at 10 kHz, scanning four regions at 0.1 m/s along x in a meander (y steps
# of 0.3 m between regions: y = -0.45, -0.15, 0.15, 0.45 m), 12 s per region (0.083 Hz resolution,
# enough for a 0.15 Hz wide peak), jerk-limited transitions with mass feedforward.
#
# Disturbances (twin/disturbances.h has the full physical story):
#  - motor cogging: 0.35 N ripple at pitch 15.29 mm -> a line at v / pitch = 6.54 Hz (omega_x = 41.1 rad/s)
#  - coarse stage through the gravity canceller: 5-10 Hz band noise (0.2 N RMS), and the coarse-stage
#    cross beam's 7.5 Hz bending mode (0.6 N at the antinode, mode shape cos(pi y / 1 m)): strong in
#    regions 2 and 3 (|y| = 0.15 m, transmission 0.89), weak in 1 and 4 (|y| = 0.45 m, 0.16)
#  - ground: broadband 0.05 N (50 Hz low-pass) plus floor modes at 12 Hz and 23 Hz
#  - sensor: 0.3 count RMS white noise, quantized to 1 count (1 nm / 1 nrad)
# Without a peak filter the x error peaks at 6.54 Hz in regions 1 and 4 and at 7.5 Hz in regions 2
# and 3; the 5-10 Hz band carries most of the error; x RMS ~45 count.
#
# Loop (twin/controller.h): tuned like the paper's stage, 30 Hz crossover with GM 17.5 dB and PM 37 deg
# on x, close to the design's g_m = 4 dB / Phi_m = 20 deg circle (section 4.2). The designed filter
# therefore sits on the circle condition, as in the paper's Figs. 13-14: offline (stage_sim export +
# designer design) rho 0.72, eta 0.034 (peak gain 21, 27 dB), active eq. 19 at 7.5 Hz and eq. 20 at
# 31.4 Hz, x 45 -> 11 count (eq. 29). The well-damped loop of earlier versions, on which no condition
# binds and the filter goes to rho = 1, is scenarios/robust_controller.yaml.
#
# Cross-axis paths of the paper's Fig. 18 discussion (twin/plant.h): the x error motion is read by
# the y, tz, z and tx measurements (sensor_crosstalk column x: -1.0 %, +1.0 %, -1.2 %, +1.0 %: the
# y head's residual angle to the x mirror, the gain mismatch of the two x beams over the tz
# baseline, the 45 deg z mirrors (mean -1.2 %) and their 1 % difference over the 1 m tx baseline),
# and f_x acts 12 mm off the CoG in y and 20 mm in z (fx_point_m), while the coarse-stage force
# enters through the gravity canceller with its own lever arms (band_coupling tz, tx, ty). On this
# loop S_x(6.5 - 7.5 Hz) is 0.12 - 0.17 at about -140 deg: the filter removes the x motion there,
# so tz falls (-5 %: the yaw of the net x force at 12 mm), and the terms that partly cancelled the
# canceller's torques vanish, so ty (+8 %: the net x force at 20 mm) and tx (+1 %: the tx sensor's
# x) rise. y and z move by only ~0.3 %: their errors (15.7 and 24.1 count RMS) are their own
# coarse-stage and ground forces, and the x path alone puts 0.11 count RMS into y; a 2 % drop
# would need 8-10 % cross-talk (y <- x, z <- x), 8-10x what beam alignment gives, or y and z own
# errors of ~2-3 count. The twin does not fake that part of Fig. 18.
#
# Required keys: seed, control_rate_hz. Every other key may be omitted (then the value below is the
# default). This file lists every value; `stage_sim export` writes the same form as
# scenario.resolved.yaml next to its output.
name: "paper_x_axis"
seed: 20240613
control_rate_hz: 10000.0  # servo rate, Hz
record_rate_hz: 2000.0  # errors.csv rate, Hz (divides control_rate_hz)
plant:  # 6-DOF plant (twin/plant.h); count = 1 nm / 1 nrad
  mass_x_kg: 700.0  # kg
  mass_y_kg: 500.0  # kg
  mass_z_kg: 500.0  # kg
  inertia_tz_kgm2: 350.0  # kg m^2
  inertia_tx_kgm2: 180.0  # kg m^2
  inertia_ty_kgm2: 220.0  # kg m^2
  fx_point_m: [0.0, 0.012, 0.02]  # line of action of f_x rel. CoG, m
  fy_point_m: [-0.01, 0.0, 0.015]  # m
  fz_point_m: [0.008, -0.01, 0.0]  # m
  sensor_point_m: [0.005, -0.004, 0.03]  # point of control rel. CoG, m
  sensor_crosstalk:  # count per count, rows = outputs
    - [1.0, 0.008, 0.005, 0.0, 0.0, 0.0]
    - [-0.01, 1.0, 0.007, 0.0, 0.0, 0.0]
    - [0.01, -0.012, 1.0, 0.0, 0.0, 0.0]
    - [-0.012, 0.0, 0.0, 1.0, 0.009, -0.011]
    - [0.01, 0.005, 0.0, 0.015, 1.0, -0.005]
    - [-0.007, 0.0, 0.0, 0.006, 0.008, 1.0]
  delay_s: 0.00025  # actuator + computation delay tau, s
  sensor_count_per_m: 1000000000.0  # count per m
  sensor_count_per_rad: 1000000000.0  # count per rad
  modes:  # flexible modes
    - freq_hz: 165.0  # Hz
      damping: 0.015  # zeta
      modal_gain: 0.00035714285714285714  # 1/kg or 1/(kg m^2)
      shape_in: [1.0, 0.02, 0.0, 0.0, 0.0, 0.03]  # phi_in per axis input
      shape_out: [1.0, 0.0, 0.01, 0.0, 0.0, 0.025]  # phi_out per axis output
    - freq_hz: 140.0  # Hz
      damping: 0.02  # zeta
      modal_gain: 0.0006  # 1/kg or 1/(kg m^2)
      shape_in: [0.015, 1.0, 0.0, 0.0, 0.03, 0.0]  # phi_in per axis input
      shape_out: [0.0, 1.0, 0.015, 0.0, 0.02, 0.0]  # phi_out per axis output
    - freq_hz: 190.0  # Hz
      damping: 0.012  # zeta
      modal_gain: 0.0008571428571428571  # 1/kg or 1/(kg m^2)
      shape_in: [0.02, 0.03, 1.0, 0.0, 0.0, 0.0]  # phi_in per axis input
      shape_out: [0.01, 0.02, 1.0, 0.0, 0.0, 0.0]  # phi_out per axis output
    - freq_hz: 120.0  # Hz
      damping: 0.02  # zeta
      modal_gain: 0.0006  # 1/kg or 1/(kg m^2)
      shape_in: [0.0, 0.0, 0.0, 1.0, 0.03, 0.02]  # phi_in per axis input
      shape_out: [0.0, 0.0, 0.0, 1.0, 0.04, 0.02]  # phi_out per axis output
    - freq_hz: 210.0  # Hz
      damping: 0.015  # zeta
      modal_gain: 0.0013888888888888889  # 1/kg or 1/(kg m^2)
      shape_in: [0.0, 0.01, 0.0, 0.03, 1.0, 0.0]  # phi_in per axis input
      shape_out: [0.0, 0.0, 0.0, 0.02, 1.0, 0.015]  # phi_out per axis output
    - freq_hz: 245.0  # Hz
      damping: 0.01  # zeta
      modal_gain: 0.0011363636363636363  # 1/kg or 1/(kg m^2)
      shape_in: [0.02, 0.0, 0.0, 0.02, 0.0, 1.0]  # phi_in per axis input
      shape_out: [0.01, 0.0, 0.0, 0.03, 0.0, 1.0]  # phi_out per axis output
controller:  # fixed diagonal controller per axis (twin/controller.h); defaults from the plant
  x:
    bandwidth_hz: 30.0  # target gain crossover f_c, Hz
    nominal_mass: 700.0  # m_n (kg) or J_n (kg m^2) of the nominal model
    sensor_gain: 1000000000.0  # k_s, count per m (or rad)
    integral_ratio: 0.125  # w_i / w_c
    derivative_ratio: 0.0  # w_c / w_d (0 = no D)
    derivative_filter_ratio: 8.0  # w_df / w_c
    dob_cutoff_hz: 8.0  # DOB Q cut-off, Hz (0 = no DOB)
    dob_damping: 1.0  # zeta_q
    lead_zero_hz: 12.0  # phase-lead zero, Hz (0 = no lead)
    lead_pole_hz: 75.0  # phase-lead pole, Hz
    notch_hz: 165.0  # notch, Hz (0 = no notch)
    notch_depth: 0.1  # gain at the notch frequency (ratio)
    notch_width: 0.15  # zeta_p of the notch
    lowpass_hz: 0.0  # 2nd-order low-pass, Hz (0 = none)
    lowpass_damping: 0.7  # zeta_lp
  y:
    bandwidth_hz: 30.0  # target gain crossover f_c, Hz
    nominal_mass: 500.0  # m_n (kg) or J_n (kg m^2) of the nominal model
    sensor_gain: 1000000000.0  # k_s, count per m (or rad)
    integral_ratio: 0.125  # w_i / w_c
    derivative_ratio: 0.0  # w_c / w_d (0 = no D)
    derivative_filter_ratio: 8.0  # w_df / w_c
    dob_cutoff_hz: 8.0  # DOB Q cut-off, Hz (0 = no DOB)
    dob_damping: 1.0  # zeta_q
    lead_zero_hz: 12.0  # phase-lead zero, Hz (0 = no lead)
    lead_pole_hz: 75.0  # phase-lead pole, Hz
    notch_hz: 140.0  # notch, Hz (0 = no notch)
    notch_depth: 0.1  # gain at the notch frequency (ratio)
    notch_width: 0.15  # zeta_p of the notch
    lowpass_hz: 0.0  # 2nd-order low-pass, Hz (0 = none)
    lowpass_damping: 0.7  # zeta_lp
  tz:
    bandwidth_hz: 30.0  # target gain crossover f_c, Hz
    nominal_mass: 350.0  # m_n (kg) or J_n (kg m^2) of the nominal model
    sensor_gain: 1000000000.0  # k_s, count per m (or rad)
    integral_ratio: 0.125  # w_i / w_c
    derivative_ratio: 0.0  # w_c / w_d (0 = no D)
    derivative_filter_ratio: 8.0  # w_df / w_c
    dob_cutoff_hz: 8.0  # DOB Q cut-off, Hz (0 = no DOB)
    dob_damping: 1.0  # zeta_q
    lead_zero_hz: 12.0  # phase-lead zero, Hz (0 = no lead)
    lead_pole_hz: 75.0  # phase-lead pole, Hz
    notch_hz: 190.0  # notch, Hz (0 = no notch)
    notch_depth: 0.1  # gain at the notch frequency (ratio)
    notch_width: 0.15  # zeta_p of the notch
    lowpass_hz: 0.0  # 2nd-order low-pass, Hz (0 = none)
    lowpass_damping: 0.7  # zeta_lp
  z:
    bandwidth_hz: 30.0  # target gain crossover f_c, Hz
    nominal_mass: 500.0  # m_n (kg) or J_n (kg m^2) of the nominal model
    sensor_gain: 1000000000.0  # k_s, count per m (or rad)
    integral_ratio: 0.125  # w_i / w_c
    derivative_ratio: 0.0  # w_c / w_d (0 = no D)
    derivative_filter_ratio: 8.0  # w_df / w_c
    dob_cutoff_hz: 8.0  # DOB Q cut-off, Hz (0 = no DOB)
    dob_damping: 1.0  # zeta_q
    lead_zero_hz: 12.0  # phase-lead zero, Hz (0 = no lead)
    lead_pole_hz: 75.0  # phase-lead pole, Hz
    notch_hz: 120.0  # notch, Hz (0 = no notch)
    notch_depth: 0.1  # gain at the notch frequency (ratio)
    notch_width: 0.15  # zeta_p of the notch
    lowpass_hz: 0.0  # 2nd-order low-pass, Hz (0 = none)
    lowpass_damping: 0.7  # zeta_lp
  tx:
    bandwidth_hz: 30.0  # target gain crossover f_c, Hz
    nominal_mass: 180.0  # m_n (kg) or J_n (kg m^2) of the nominal model
    sensor_gain: 1000000000.0  # k_s, count per m (or rad)
    integral_ratio: 0.125  # w_i / w_c
    derivative_ratio: 0.0  # w_c / w_d (0 = no D)
    derivative_filter_ratio: 8.0  # w_df / w_c
    dob_cutoff_hz: 8.0  # DOB Q cut-off, Hz (0 = no DOB)
    dob_damping: 1.0  # zeta_q
    lead_zero_hz: 12.0  # phase-lead zero, Hz (0 = no lead)
    lead_pole_hz: 75.0  # phase-lead pole, Hz
    notch_hz: 210.0  # notch, Hz (0 = no notch)
    notch_depth: 0.1  # gain at the notch frequency (ratio)
    notch_width: 0.15  # zeta_p of the notch
    lowpass_hz: 0.0  # 2nd-order low-pass, Hz (0 = none)
    lowpass_damping: 0.7  # zeta_lp
  ty:
    bandwidth_hz: 30.0  # target gain crossover f_c, Hz
    nominal_mass: 220.0  # m_n (kg) or J_n (kg m^2) of the nominal model
    sensor_gain: 1000000000.0  # k_s, count per m (or rad)
    integral_ratio: 0.125  # w_i / w_c
    derivative_ratio: 0.0  # w_c / w_d (0 = no D)
    derivative_filter_ratio: 8.0  # w_df / w_c
    dob_cutoff_hz: 8.0  # DOB Q cut-off, Hz (0 = no DOB)
    dob_damping: 1.0  # zeta_q
    lead_zero_hz: 12.0  # phase-lead zero, Hz (0 = no lead)
    lead_pole_hz: 75.0  # phase-lead pole, Hz
    notch_hz: 245.0  # notch, Hz (0 = no notch)
    notch_depth: 0.1  # gain at the notch frequency (ratio)
    notch_width: 0.15  # zeta_p of the notch
    lowpass_hz: 0.0  # 2nd-order low-pass, Hz (0 = none)
    lowpass_damping: 0.7  # zeta_lp
disturbances:  # input forces (N, N m) and sensor (twin/disturbances.h)
  update_decimation: 10  # random forces at control_rate / this
  cogging:  # F = A sin(2 pi x / pitch + phi): line at v / pitch
    amplitude_N: 0.35  # A, N
    pitch_m: 0.01529  # magnet pitch, m
    phase_rad: 0.0  # phi, rad
    coupling: [1.0, 0.05, 0.01, 0.0, 0.0, 0.0]  # per axis, N/N or N m/N
  gravity_canceller:  # coarse stage through the gravity canceller
    band_lo_hz: 5.0  # Hz
    band_hi_hz: 10.0  # Hz
    band_force_rms_N: 0.2  # RMS of the band force, N
    band_coupling: [1.0, 0.4, 0.02, 0.6, 0.05, 0.05]  # per axis
    mode_freq_hz: 7.5  # coarse-stage beam mode, Hz
    mode_force_amplitude_N: 0.6  # at the antinode, N
    mode_linewidth_hz: 0.01  # phase-wander FWHM, Hz
    beam_length_m: 1.0  # L, m
    beam_center_y_m: 0.0  # y_c, m
    mode_coupling: [1.0, 0.1, 0.01, 0.3, 0.02, 0.02]  # per axis
  ground:  # ground vibration: broadband + floor modes
    broadband_force_rms_N: 0.05  # N
    broadband_corner_hz: 50.0  # Hz
    floor_modes:  # resonators driven by white noise
      - freq_hz: 12.0  # Hz
        damping: 0.02  # zeta
        force_rms_N: 0.03  # N
      - freq_hz: 23.0  # Hz
        damping: 0.03  # zeta
        force_rms_N: 0.03  # N
    coupling: [1.0, 1.0, 0.05, 1.0, 0.05, 0.05]  # per axis
  sensor:  # sensor noise and quantization
    noise_rms_count: [0.3, 0.3, 0.3, 0.3, 0.3, 0.3]  # count RMS per axis
    quantize: true  # round to integer count
scan:  # meander scan (twin/scan.h)
  regions: 4  # scan regions R
  velocity_m_s: 0.1  # scan velocity along x, m/s
  region_duration_s: 12.0  # s per region
  max_acceleration_m_s2: 1.0  # m/s^2
  max_jerk_m_s3: 10.0  # m/s^3
  settle_s: 0.5  # s at constant velocity before a region
  lead_in_s: 0.2  # s
  lead_out_s: 0.2  # s
  meander: true  # alternate the x direction
  y_start_m: -0.45  # y of region 1, m
  y_step_m: 0.3  # y offset between regions, m
  y_max_velocity_m_s: 0.2  # m/s
identification:  # closed-loop multisine FRF experiment (twin/identification.h)
  f_lo_hz: 1.0  # Hz
  f_hi_hz: 500.0  # Hz
  grid_points: 1000  # log-spaced FRF points
  period_s: 5.0  # multisine period, s
  skip_periods: 1  # transient periods discarded
  measure_periods: 4  # averaged periods
  excitation_rms: [60.0, 40.0, 30.0, 40.0, 15.0, 20.0]  # N or N m per input (flat multisine)
  boost_corner_hz: 10.0  # line amplitude x (corner / f)^2 below it, Hz (0 = flat)
# Physical expectations of `twin regress` (monitor/regress/expectations.h; the twin ignores this block):
# the designer finds the 6.54 Hz cogging line (v / pitch = 0.1 / 0.01529 m) as the dominant x
# error frequency and puts the filter there; the optimum touches the circle condition (eq. 20, the
# paper's Figs. 13-14); x RMS drops by at least 60 % and agrees with the eq. 29 prediction within
# 10 %; the loop with the filter keeps eqs. 20-21. The other axes, with the same disturbance
# realization before and after (measured by `twin run --repeat-disturbance`: x -75.6 %, y -0.26 %,
# tz -4.8 %, z -0.26 %, tx +1.0 %, ty +8.0 %): tz, y and z lower (the x motion they read is
# smaller), tx and ty higher (the torques that partly cancelled their canceller torques vanish).
# The paper's size of the y and z drop (the issue asked for >= 2 %) is not checked: at this stage's
# magnitudes it is out of reach of the paths the twin models (see the Fig. 18 note above and
# twin/plant.h for the numbers).
expect:
  run: {scans: 3, after_filter: 1, timeout_s: 240, repeat_disturbance: true}
  feasible: true
  filter_applied: true
  dominant_hz: {value: 6.54, tolerance: 0.03}
  filter_hz: {value: 6.54, tolerance: 0.03}
  filter_near_dominant: 0.10
  binding: circle
  rms:
    x: {max_ratio: 0.40, min_before: 40}
    y: {max_ratio: 0.999}
    tz: {max_ratio: 0.98}
    z: {max_ratio: 0.999}
    tx: {min_ratio: 1.005}
    ty: {min_ratio: 1.03}
  prediction_tolerance: 0.10
  margins_held: true
  rejected: {max: 0}
  samples_lost: 0
