# Outdoor noise profile: the paper's fen site. Peat hummocks up to 10 cm,
# grass that makes the tracks slip (Pecka et al. 2017 report ICR factors of
# 1.1-1.5 on grass), dual-antenna RTK mostly fixed at about 1.4 cm CEP, and the depth
# camera's noisier daylight behaviour. Keys are those of the `sim:` section
# of config/wetexplorer.yaml; that section's own keys are laid over these.
# Open-loop motors lose speed to the grass and peat (more on soft ground)
# and climbing: the velocity loop makes it up.
motor_load_droop: 0.06
motor_grade_droop: 1.0
terrain:
  bump_amplitude_m: 0.10
  bump_wavelength_m: 0.8
slip:
  icr_factor: 1.25
  longitudinal_slip: 0.03
  slip_noise: 0.01
  lateral_gain: 0.05
  turn_slip_per_rps: 0.03
# Open field: RTK fixed most of the time. The fix's error per axis is white
# noise (8 mm), each antenna's multipath (7 mm, minutes standing, metres
# driving) and the atmosphere and base (5 mm, 20 min): 11.7 mm per axis in
# all, 1.4 cm CEP (ZED-F9P datasheet: 1 cm + 1 ppm CEP). The moving-base
# vector: 5 mm white and the two antennas' multipath, 0.9 deg at our 0.6 m
# baseline (datasheet 0.4 deg 50 % at 1 m, 0.59 deg 1 sigma). Float spells,
# outages and wrong fixes are assumptions (fidelity.md §2: no published
# dwell times); 50-80 ms from the time of validity to the bytes.
gnss:
  horizontal_sigma_m: 0.008
  vertical_sigma_m: 0.012
  relative_sigma_m: 0.005
  multipath_sigma_m: 0.007
  multipath_tau_s: 120
  multipath_length_m: 3.0
  atmosphere_sigma_m: 0.005
  atmosphere_tau_s: 1200
  float_sigma_m: 0.30
  float_tau_s: 30
  latency_s: 0.05
  latency_jitter_s: 0.03
  float_spells_per_h: 6
  float_spell_mean_s: 12
  outages_per_h: 1
  outage_mean_s: 5
  reconvergence_s: 8
  wrong_fixes_per_h: 0.5
  wrong_fix_offset_m: 0.24
  wrong_fix_mean_s: 4
camera:
  depth_noise_per_m2: 0.006    # daylight washes out the projector: 6 mm at 1 m
  hole_fraction: 0.02
  edge_hole_fraction: 0.4
  sun_variation: 0.35          # sun and cloud shadow
  rgb_noise: 3.0
ring_survey_sigma_m: 0.015   # an RTK pole survey: the true collars 1-2 cm from the site file
# Track vibration, RMS per m/s of speed (an assumption: no measured level for
# small tracked robots was found, fidelity.md §3): tussocks and peat.
imu:
  vibration_g_per_mps: 0.05
  vibration_dps_per_mps: 0.3
