# Indoor noise profile: the paper's laboratory trials. A flat floor, tracks
# that barely slip, no satellite sky (the receiver reports no fix), and the
# depth camera's clean indoor noise. Keys are those of the `sim:` section of
# config/wetexplorer.yaml; that section's own keys are laid over these.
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
