# Outdoor noise profile: the paper's fen site. Peat hummocks up to 10 cm,
# grass that makes the tracks slip (Pecka et al. 2017 report ICR factors of
# 1.1-1.5 on grass), dual-antenna RTK fixed at about 1.5 cm, and the depth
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
gnss:
  horizontal_sigma_m: 0.015
  vertical_sigma_m: 0.025
  relative_sigma_m: 0.007
camera:
  depth_noise_per_m2: 0.006    # daylight washes out the projector: 6 mm at 1 m
  hole_fraction: 0.02
  edge_hole_fraction: 0.4
  sun_variation: 0.35          # sun and cloud shadow
  rgb_noise: 3.0
ring_survey_sigma_m: 0.015   # an RTK pole survey: the true collars 1-2 cm from the site file
