# Indoor noise profile: the paper's laboratory trials. A flat floor, tracks
# that barely slip, no satellite sky (the receiver reports no fix), and the
# depth camera's clean indoor noise. Keys are those of the `sim:` section of
# config/wetexplorer.yaml; that section's own keys are laid over these.
motor_load_droop: 0.01   # a smooth floor barely loads the motors
terrain:
  bump_amplitude_m: 0.0
slip:
  icr_factor: 1.05
  longitudinal_slip: 0.005
  slip_noise: 0.002
  lateral_gain: 0.0
  turn_slip_per_rps: 0.005
gnss:
  outages_s: [[0, 1.0e9]]     # indoors: no fix at all
camera:
  depth_noise_per_m2: 0.0015   # clean indoor active stereo: 1.5 mm at 1 m
  hole_fraction: 0.002
  edge_hole_fraction: 0.2
  sun_variation: 0.03          # ceiling lights
  rgb_noise: 1.5
ring_survey_sigma_m: 0.005   # a tape and a square in the lab: the true collars within millimetres of the site file
# Track vibration, RMS per m/s of speed (an assumption: no measured level for
# small tracked robots was found, fidelity.md §3): a smooth floor.
imu:
  vibration_g_per_mps: 0.01
  vibration_dps_per_mps: 0.05
# The lab's peat cores: no sun on the chamber, a steady room.
gas:
  sun_warming_k: 0.0
  air_temperature_k: 293.15
  air_temperature_sigma_k: 1.0
