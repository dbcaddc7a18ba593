# WetExplorer configuration. SI units throughout (m, s, rad, Hz, A, V, ohm);
# a unit suffix on a key says the unit. Relative paths resolve against this
# file's folder (site_file) or the working directory (database.path).
# Any value can be overridden on the command line:
#   wetexplorer serve --set robot.loop.executor.sim_speed=10 --set server.port=9000

# The site: datum of the map frame, rings, no-go zones, start pose, demo route.
site_file: sites/demo.yaml

robot:
  # Tracked base modelled as differential drive (paper, "Kinematic Model").
  kinematics:
    track_separation_m: 0.56   # b: distance between the track centre lines
    sprocket_radius_m: 0.10    # r: equivalent sprocket radius
    gear_ratio: 30             # motor turns per sprocket turn (1:30 spur gearbox)
    max_motor_rpm: 3000        # motor-side limit; 3000 r/min -> 1.05 m/s at the track

  # The chassis outline for collision checks: a rectangle in base_link.
  footprint:
    length_m: 0.90
    width_m: 0.70
    center_offset_x_m: 0.0   # rectangle centre ahead of base_link

  # Static transforms T_parent_child from base_link (x forward, y left, z up,
  # origin on the ground between the tracks). rpy is roll, pitch, yaw (ZYX).
  frames:
    - {parent: base_link, child: imu, xyz_m: [0.0, 0.0, 0.30], rpy_rad: [0.0, 0.0, 0.0]}
    # Dual-antenna RTK: main antenna at the back, moving-base baseline 0.60 m along x.
    - {parent: base_link, child: gps_main, xyz_m: [-0.30, 0.0, 0.65], rpy_rad: [0.0, 0.0, 0.0]}
    - {parent: base_link, child: gps_aux, xyz_m: [0.30, 0.0, 0.65], rpy_rad: [0.0, 0.0, 0.0]}
    # RGB-D cameras, optical frames (x right, y down, z forward). The target
    # view looks 50 deg down at the ground ahead of the chamber; the terrain
    # view, on a bracket ahead of the chamber, looks ahead 25 deg down.
    - {parent: base_link, child: camera_target, xyz_m: [0.45, 0.0, 0.55], rpy_rad: [-2.4435, 0.0, -1.5708]}
    - {parent: base_link, child: camera_terrain, xyz_m: [0.80, 0.0, 0.50], rpy_rad: [-2.0071, 0.0, -1.5708]}
    # Tool centre point: centre of the chamber rim with the lift at the top.
    - {parent: base_link, child: tcp, xyz_m: [0.60, 0.0, 0.30], rpy_rad: [0.0, 0.0, 0.0]}

  # Orbbec Gemini 335L-like RGB-D cameras at 640 x 400 (about 90 x 64 deg),
  # colour registered to depth. `frame` is the optical frame above.
  cameras:
    - {name: target, frame: camera_target, width_px: 640, height_px: 400, fx_px: 320, fy_px: 320,
       cx_px: 319.5, cy_px: 199.5, min_range_m: 0.15, max_range_m: 6.0}
    - {name: terrain, frame: camera_terrain, width_px: 640, height_px: 400, fx_px: 320, fy_px: 320,
       cx_px: 319.5, cy_px: 199.5, min_range_m: 0.15, max_range_m: 6.0}

  # The paper's two UKFs (robot/localization). The GNSS lever arms are the
  # gps_main and gps_aux frames above. Odometry noise grows with speed and
  # turn rate: sigma = base + k |v| (+ k |w|), because that is when tracks slip.
  localization:
    output_rate_hz: 20               # map -> base_link for control and telemetry
    twist_rate_hz: 250               # velocity UKF twist + AHRS into the position UKF (every IMU sample)
    stationary_twist_rate_hz: 10     # the same while standing still (a closure): a held zero twist is exact
    stationary_after_s: 0.5          # standing = encoder counts unchanged this long
    stationary_max_speed_mps: 0.01   # ... and the velocity UKF's twist below these
    stationary_max_yaw_rate_rps: 0.02
    accel_range_mps2: 78.45          # the IMU's full scale (+-8 g): a sample at it is clipped
    encoder_accel_tau_s: 0.1         # the encoder speed's rate of change, smoothed, for the attitude
    gnss_latency_s: 0.05             # the receiver's time of validity to bytes, measured against its PPS
    # Roll and pitch: `own` runs the robot's attitude filter on the raw IMU
    # samples with the body's acceleration (from the twist) taken out;
    # `device` takes the IMU's own AHRS orientation, which leans in turns.
    attitude:
      source: own
      kp: 0.2                        # pull towards gravity [rad/s]: a 5 s crossover
      ki: 0.002                      # gyro bias learning [rad/s^2]
      max_bias_dps: 0.5
      accel_gate_mps2: 1.5           # |f - a| this far from g: a shock, no correction
    velocity_ukf:                    # encoders + IMU -> body twist
      odom_vx_sigma_mps: 0.01
      odom_vx_sigma_per_mps: 0.05
      odom_vx_sigma_per_rps: 0.03
      odom_vy_sigma_mps: 0.005       # the no-side-slip constraint
      odom_vy_sigma_per_mps2: 0.15
      odom_vz_sigma_mps: 0.3         # loose: on hummocks the body heaves, the accelerometer sees it
      odom_wz_sigma_rps: 0.02
      odom_wz_sigma_per_rps: 0.4     # the ICR shift: encoder yaw rate 10-50 % high on grass
      gyro_sigma_dps: 0.1            # PhidgetSpatial white noise per sample
      accel_sigma_mps2: 0.05
      accel_bias_sigma_mps2: 0.05    # the accelerometer's z error (bias, scale on 1 g): learned
      accel_bias_random_walk: 1.0e-4 # [m/s^2/sqrt(s)]
      odometry_timeout_s: 0.5
      imu_timeout_s: 0.1
    # Rings registered by perception are surveyed landmarks: where the robot
    # sees one against where the site puts it corrects the map pose (position
    # and yaw). Indoors, on odometry alone, this is what bounds the drift.
    ring_landmarks:
      enabled: true
      sigma_m: 0.015                 # the survey (RTK pole: 1-2 cm) and the registration, per axis [m]
      sigma_per_m: 0.02              # odometry from the capture to the fusion, per metre driven
    position_ukf:                    # + AHRS attitude + dual-antenna RTK -> pose in map
      attitude_sigma_deg: 0.05
      float_inflation: 3.0           # RTK float: the receiver's accuracies times this
      # The RTK error correlated over minutes (multipath and atmosphere, about
      # 9 mm per axis at the ZED-F9P's 1 cm CEP) and the antennas' mounting
      # (5 mm): a floor under the covariance, since averaging epochs cannot
      # shrink it (bench localization: NEES 3.3, inside its 95 % bounds).
      gnss_correlated_sigma_m: 0.011          # per horizontal axis
      gnss_correlated_vertical_sigma_m: 0.018
      gate_position: 16.27           # chi-square 99.9 %, 3 dof: a 1 m jump at RTK fixed is rejected
      gate_heading: 10.83            # chi-square 99.9 %, 1 dof
      gate_landmark: 13.82           # chi-square 99.9 %, 2 dof: a registered ring against its survey
      gate_after_outage: 1.0e4       # the first fixes after an outage may correct a drift
      recovery_window_s: 3.0
      gnss_timeout_s: 1.0            # no accepted fix for this long is an outage
      reinit_after_s: 15.0           # RTK fixed but rejected this long: restart from the fix (a wrong fix is held seconds)
      twist_timeout_s: 0.5
      history_s: 1.0                 # late GNSS epochs up to this old are replayed
      max_output_step_m: 0.04        # corrections reach the output at most 4 cm per 50 ms
      position_random_walk: 0.002
      velocity_random_walk: 0.001    # the accelerometer carries the velocity between twists
      accel_sigma_mps2: 0.02         # accelerometer noise (0.0027 m/s^2 a sample) with room for vibration
      # The tracks' slip, learnt from RTK: odometry scale, its growth with the
      # yaw rate, and the side-slip gain k (vy = k vx wz).
      scale_random_walk: 0.005
      turn_slip_random_walk: 0.0015
      lateral_slip_random_walk: 0.0015

  # The paper's ring pose pipeline on the target camera (robot/perception):
  # mask -> masked depth -> centroid guess -> FPFH + SAC -> point-to-plane ICP.
  # It looks while a surveyed ring is in view within max_range_m of the camera; the
  # estimate runs on its own thread and lands in map through the frames tree.
  perception:
    enabled: true
    camera: target
    rate_hz: 2
    max_range_m: 1.0             # beyond it the chamber hides the ground from this camera
    max_survey_offset_m: 0.3     # farther from every surveyed ring: not one of them
    while_following: false       # navigating: look only while targeting, aligning and backing out
    method: global_icp           # icp | global | global_icp
    min_overlap: 0.2             # the paper's success threshold
    detector:                    # the classical detector (the default)
      max_saturation: 0.25
      min_relative_value: 1.1    # seed: V over the frame's median
      seed_max_saturation: 0.12  # or a grey this neutral (a collar in the robot's shadow)
      grow_relative_value: 0.6   # shaded walls
    model:                       # a YOLO-seg ONNX model instead; empty path: classical
      path: ""
      input_size: 640
      ring_class: 0
      score_threshold: 0.5

  # Closed-loop navigation (robot/navigation, robot/control): Hybrid-A* to a
  # ring's staging pose on the planning worker, Regulated Pure Pursuit along
  # the path, then the chamber's TCP over the ring by the paper's PI law on
  # the odometry + IMU estimate (no GNSS jumps in the last 45 cm).
  navigation:
    max_replans: 4               # give up after this many replans
    replan_tracking_error_m: 0.30  # farther from the path than this: replan
    blocked_replan_after_s: 1.0  # stopped by the collision look-ahead this long: replan
    timeout_s: 300               # a whole navigation, alignment included
    ring_wait_s: 4.0             # at the staging pose, wait this long for registered frames
    ring_frames: 3               # registered frames averaged into the alignment's target
    retarget_until_m: 0.0        # fresh frames refine the target while the TCP is farther
                                 # (the collar stays in view under the chamber to the end)
    ring_max_offset_m: 0.30      # a frame farther than this from the survey is not the ring
    backout_max_m: 1.0           # standing over a collar (after a closure): straight back this far at most
    backout_speed_mps: 0.10      # before planning from a clear pose
    after_closure_backout_m: 0.30  # leaving a ring just sampled: straight back this far first
    pure_pursuit:                # Nav2's Regulated Pure Pursuit with the paper's values
      desired_speed_mps: 0.20    # paper
      lookahead_time_s: 1.5      # paper: lookahead = |v| x this, within the two below
      min_lookahead_m: 0.20       # (Nav2 0.3) a shorter chord cuts the 0.2-0.3 m turns less
      max_lookahead_m: 0.90
      rotate_to_heading_angle_rad: 0.785  # paper: pivot when the carrot is 45 deg off
      rotate_to_heading_rate_rps: 1.0
      rotate_exit_fraction: 0.5  # pivot until the carrot is within half of that
      rotate_gain: 2.0           # pivot rate per rad near the final heading [1/s]
      max_yaw_rate_rps: 1.0
      max_linear_accel_mps2: 0.4
      max_angular_accel_rps2: 3.2
      regulated_min_radius_m: 0.40  # slow down on arcs tighter than this (Nav2: 0.9 m; this
                                    # base turns on the spot, its plans turn at 0.2 m)
      regulated_min_speed_mps: 0.05
      cost_scaling_dist_m: 0.15  # slow down when the body's outline is closer than this to a
                                 # lethal cell (Nav2 measures from the centre: 0.3-0.6 m)
      cost_scaling_gain: 1.0
      approach_scaling_dist_m: 0.30  # slow down over the last of a segment (goal or cusp)
      min_approach_speed_mps: 0.05
      goal_tolerance_m: 0.05     # the staging pose; the TCP alignment does the millimetres
      goal_yaw_tolerance_rad: 0.035
      cusp_tolerance_m: 0.05
      collision_lookahead_s: 1.0  # the commanded arc, checked on the costmap with the footprint
      use_curvature_regulation: true
      use_cost_regulation: true
    alignment:                   # the paper's planar PI law on the TCP (lever: the tcp frame)
      kp_along: 0.8              # [1/s]
      ki_along: 0.15             # [1/s^2]
      kp_across: 1.0
      ki_across: 0.15
      integral_limit_m_s: 0.02   # anti-windup bound of each integral
      max_speed_mps: 0.08
      max_yaw_rate_rps: 0.35
      max_accel_mps2: 0.25
      min_speed_mps: 0.004       # the least TCP speed commanded (tracks stall below it)
      tolerance_m: 0.003         # aligned within 3 mm
      settle_m: 0.001            # inside it, keep closing in to 1 mm for at most settle_s
      settle_s: 2.0
      timeout_s: 40
      gravity_correction: true   # the hanging chamber lands where its pivot is on a slope
      pivot_above_rim_m: 0.25    # gimbal pivot above the chamber rim

  # Twist -> inverse kinematics -> motor set-points, with a PID per track on
  # the encoder-measured speed: the motor controller runs open loop and the
  # peat and slopes pull the motors below their set-point.
  velocity_loop:
    enabled: true
    kp: 0.6                      # r/min added per r/min of error
    ki: 4.0                      # [1/s]
    kd: 0.0
    max_correction_rpm: 900      # the PID's share is limited to this per track
    stop_rpm: 5                  # target and measurement below this: the loop rests

  loop:
    executor:
      mode: paced        # paced: follows the wall clock; lockstep: as fast as possible (batch runs)
      sim_speed: 1.0     # simulated seconds per wall second in paced mode (twin only)
      realtime_priority: 0  # 1-99: the loop thread under SCHED_FIFO (needs CAP_SYS_NICE; keeps its period under server load); 0: off
    rates_hz:
      encoders: 50       # motor controller reports and odometry
      control: 30        # controller and mode logic (the paper's ~30 Hz)
      telemetry: 20      # telemetry snapshots (WebSocket, status)
      battery: 1         # battery monitor
      pose_log: 5        # pose rows written to the database
      imu: 250           # IMU intake (PhidgetSpatial at 250 Hz)
      gnss: 10           # GNSS byte intake (the receiver sends NAV-PVT + RELPOSNED at 5 Hz)

  # Scripted demo route (site file demo_route_m), driven when no mission runs.
  demo:
    on_start: true             # start driving it as soon as the server is up
    cruise_speed_mps: 0.30     # forward speed on straight legs
    max_yaw_rate_rps: 0.8      # yaw-rate limit
    heading_gain: 1.5          # yaw rate per radian of bearing error [1/s]
    arrive_radius_m: 0.20      # a waypoint counts as reached inside this radius
    rotate_in_place_rad: 0.785 # turn on the spot above this bearing error (45 deg)

  # Operator driving; the robot stops when twists stop arriving (dead-man).
  teleop:
    timeout_s: 0.5
    max_speed_mps: 0.5
    max_yaw_rate_rps: 1.0
  # The IMU's samples drive the odometry and the position UKF: none for this
  # long and the robot stops, a mission fails (chamber raised, samples kept),
  # and motion is refused until samples come again.
  watchdog:
    imu_timeout_s: 0.2

# Global planning on the site (Nav2 Smac Hybrid-A* style; paper's penalties).
planning:
  costmap:
    resolution_m: 0.05         # cell size
    padding_m: 1.0             # margin around the site's zones and rings
    inflation_radius_m: 0.80   # >= the footprint's circumscribed radius (0.57 m here)
    cost_scaling_factor: 3.0   # k in 252 exp(-k (d - r_inscribed)) [1/m]: low and wide
    collar_radius_m: 0.15      # every ring is a no-go disc of this radius for driving
    max_side_m: 250.0          # a site mapped larger than this on a side is refused
  hybrid_astar:
    angle_bins: 72             # 5 deg heading bins
    min_turning_radius_m: 0.20 # paper
    cost_penalty: 3.0          # paper
    reverse_penalty: 2.0       # paper
    non_straight_penalty: 1.0  # paper
    change_penalty: 5.0        # paper; applied on a change of turn or of gear
    retrospective_penalty: 0.015  # Smac default: favours deeper nodes among equal costs
    allow_reverse: true
    max_iterations: 1000000
    max_planning_time_s: 2.0
    analytic_expansion_ratio: 3.5
    analytic_expansion_max_length_m: 3.0
    lookup_table_half_window_m: 1.5   # Reeds-Shepp distance table around the goal
    goal_tolerance_m: 0.0
    footprint_margin_m: 0.05   # plans keep this beyond the footprint for tracking and estimate error
    relax_after_iterations: 20000     # a search still running after this many expansions goes on
    relaxed_heuristic_weight: 1.1     #   as weighted A* (f = g + 1.1 h): bounds the slow tail
  smoother:
    w_smooth: 0.3
    w_data: 0.2
    tolerance: 1.0e-10
    max_iterations: 1000
    spacing_m: 0.05            # path resampling step
  staging:
    tcp_distance_m: 0.45       # TCP to ring centre at the staging pose (paper: 45 cm)
    tcp_offset_x_m: 0.60       # TCP ahead of base_link (the tcp frame above)
    final_tcp_distance_m: 0.10 # the straight approach is checked until the TCP is this close
    headings: 72               # candidate approach headings
    approach_step_m: 0.05
    heading_weight: 1.6        # cost (of 252) per radian the approach is turned from the bearing

# Chamber lift: STM32 stepper controller (protocol in docs/lift_protocol.md).
lift:
  steps_per_mm: 80            # stepper steps per mm of carriage travel
  max_speed_mm_s: 25
  accel_mm_s2: 50
  soft_limit_mm: 440          # never command below this (the bottom switch is at 450 mm)
  lower_max_mm: 430           # no contact down to here is a fault
  overtravel_mm: 15           # keep lowering after contact: cable slack, gasket under the chamber's weight
  home_timeout_s: 30
  move_margin_s: 5            # a move may take its ideal time plus this
  link_timeout_s: 0.5         # no reply from the controller for this long is a fault
  top_clear_mm: 5             # the top switch must open once the carriage is this far down
  fault_retry_interval_s: 10  # after a fault (not an e-stop) home again this often ...
  fault_retries: 6            # ... this many times: the chamber up and locked is the safe state

# One sampling cycle at a ring: lower, close, compute fluxes, raise.
sampling:
  closure_s: 300              # the paper's five-minute closure
  max_tcp_ring_distance_m: 0.25  # a ring must be this close under the chamber to start
  chamber_area_cm2: 318       # LI-COR 8200-01S collar area
  chamber_volume_l: 4.244     # chamber + tubing + analyzer cells
  chamber_pressure_kpa: 101.325  # until the chamber reports its own
  chamber_temperature_c: 15     # when the chamber reports none (its thermistor's reading wins)
  dead_band_s: 20             # mixing after closure, left out of the fits
  crop_end_s: 0
  hm_method: goflux           # exponential flux as goFlux reads it (slope at the dead band's end), or licor (at t0)
  gas_poll_hz: 2              # analyzer intake (they report at 1 Hz)
  analyzer_silence_s: 15      # no analyzer record this long with the chamber down: the closure fails
  lift_timeout_s: 120         # lowering until sealed, or raising until locked, at most this
  # Steps in a closure: CH4 ebullition (a bubble) or a seal breaking. A jump
  # between two lines of one slope, gap_s apart, over its standard error.
  steps:
    enabled: true
    window_s: 20              # samples on each side of a candidate
    gap_s: 10                 # left out at the step: tubing mixing, cell response
    response_tau_s: 3         # the analyzer's response through its tubing: a big step's tail is left out too
    threshold_sigma: 6
    min_precisions: 3         # and at least three analyzer precisions
    remove_rises: true        # fit the diffusive flux with the rises taken out (falls are only flagged)

# The mission executive (DESIGN.md section 6): every state has a timeout.
mission:
  require_rtk: true           # positioning waits for RTK fixed (false indoors: odometry from the start pose)
  positioning_timeout_s: 120  # RTK fixed and a converged estimate within this
  max_position_sigma_m: 0.05  # converged: horizontal 1 sigma at most this
  navigation_timeout_s: 420   # one attempt at a ring, alignment included
  sampling_margin_s: 300      # lowering and raising: the closure time plus this
  gnss_wait_timeout_s: 600    # RTK lost while driving: wait this long for it to come back
  return_timeout_s: 600       # driving back to the start
  low_battery_fraction: 0.2   # below this state of charge: finish the closure, raise, go home
  max_pause_s: 3600           # paused longer than this: the run is aborted
  # The battery check before a start: a mission that would take the battery
  # below low_battery_fraction is shortened to the rings that fit, or refused.
  battery_capacity_wh: 945    # 35 Ah at about 27 V
  idle_power_w: 185           # computers, analyzers, sensors, router
  drive_energy_wh_per_m: 0.15 # driving's extra, at 0.2 m/s
  tour_speed_mps: 0.2         # average speed along the tour
  tour_path_factor: 1.5       # planned paths over straight lines (turns, approaches)
  ring_overhead_s: 60         # per ring beyond the closure: staging, targeting, lift
  # Quality control: a closure with a leak or a bad fit is re-seated (the
  # chamber lowered again) and sampled once more; both closures are stored.
  reseat_on_bad_closure: true
  qc_min_co2_r2: 0.7          # the CO2 linear fit's R2 at least this ...
  qc_fit_min_flux_over_mdf: 10 # ... judged (with the g-factor) where CO2's flux is >= 10 MDFs (short or weak closures are noisy, not bad)
  qc_max_g_factor: 4.0        # CO2's HM/LM ratio at most this
  qc_max_co2_drop_ppm: 10     # CO2 falling this much from one 10 s mean to the next: a leak

# The digital twin (used whenever no robot is attached; the default).
sim:
  enabled: true                # false needs hardware drivers (not in this build yet)
  # Noise profile: config/sim/indoor.yaml (lab floor, no GPS, little slip),
  # config/sim/outdoor.yaml (fen: 10 cm peat bumps, grass slip, RTK GPS in an
  # open field) or config/sim/wetland_edge.yaml (outdoor by trees: RTK float
  # and outages every few minutes). A profile may `extends:` another. It
  # sets terrain, slip, IMU, GNSS and camera noise; keys given here win over it.
  profile: outdoor
  seed: 1                      # every random draw of the twin comes from this seed
  physics_rate_hz: 250         # vehicle integration rate
  motor_time_constant_s: 0.15  # first-order motor speed response
  encoder_rate_hz: 50          # motor controller report rate
  encoder_counts_per_rev: 4096 # quadrature counts per motor revolution
  encoder_rpm_noise: 1.0       # white noise on reported speed, 1 sigma [r/min]
  drive_watchdog_s: 0.5        # controller stops the motors without fresh commands
  body:                        # the true chassis, for contacts and terrain
    length_m: 0.90
    width_m: 0.70
    track_length_m: 0.80       # ground contact length of each track
  # The IMU's own errors, the same device on every ground (fidelity.md §3,
  # PhidgetSpatial 1044_0): bias random walks from the Allan minima, an
  # initial accelerometer bias and scale errors (assumptions: no datasheet
  # figure). Its attitude filter is Mahony's with x-io's default gain.
  imu:
    gyro_bias_walk_dps: 8.0e-5   # 1.4e-6 rad/s^2/sqrt(Hz)
    accel_bias_g: 0.001
    accel_bias_walk_g: 3.6e-6    # 3.5e-5 m/s^3/sqrt(Hz)
    gyro_scale_sigma: 0.003
    accel_scale_sigma: 0.003
    ahrs_kp: 0.5
  # How far the true robot is from its calibration (the frames, kinematics
  # and site file above stay what the core reads): 1 sigma, drawn per seed,
  # cut at 3 sigma. Mounting and hand-eye residuals, part tolerances and
  # collars set by hand (assumptions of ours, README "Twin fidelity").
  calibration:
    antenna_sigma_m: 0.005         # phase centre and mounting of each antenna
    imu_mount_sigma_deg: 0.3
    camera_position_sigma_m: 0.002 # hand-eye calibration residual
    camera_rotation_sigma_deg: 0.2
    track_separation_sigma: 0.01   # relative: where the tracks really bear
    sprocket_radius_sigma: 0.005   # relative: track tension and wear
    tcp_offset_sigma_m: 0.003      # the chamber's mounting
    collar_diameter_sigma_m: 0.002 # PVC pipe tolerance
    collar_height_sigma_m: 0.005   # collars pushed into the peat by hand
  # The chamber's gas (robot/sim/chamber_gas.hpp lists every key): the peat
  # under each collar a diffusion column down to its water table, so the
  # closure bends as the headspace flattens the gradient; tubing delay and
  # mixing, sun warming, a leak growing with the placement error and the
  # collar's tilt, CH4 bubbles, the analyzers' published noise.
  gas:
    water_table_min_m: 0.10        # drawn per collar
    water_table_max_m: 0.35
    air_porosity_min: 0.15         # drawn per collar: the peat's air-filled pores
    air_porosity_max: 0.50
    sun_warming_k: 3.0             # a closure in full sun (each draws none to full)
    tubing_delay_s: 6.0
    mixing_tau_s: 3.0
    leak_at_seal_radius_per_s: 3.0e-4  # assumption: a TCP at the seal's edge
    ebullition_per_h: 4.0          # mean over collars while the chamber is down
    ebullition_median_ppb: 150     # a 1 mm bubble of half CH4 is about 60 ppb here
  # The rest comes from the profile; every key can be given here as well:
  #   terrain: {bump_amplitude_m, bump_wavelength_m, resolution_m, margin_m}
  #   slip: {icr_factor, longitudinal_slip, slip_noise, lateral_gain, turn_slip_per_rps}
  #   imu: {rate_hz, gyro_bias_dps, gyro_noise_dps, gyro_bias_walk_dps, gyro_scale_sigma,
  #         accel_noise_g, accel_bias_g, accel_bias_walk_g, accel_scale_sigma,
  #         vibration_g_per_mps, vibration_dps_per_mps, track_pitch_m, ahrs_kp, ahrs_ki}
  #   gnss: {rate_hz, horizontal_sigma_m, vertical_sigma_m, relative_sigma_m,
  #          float_sigma_m, float_tau_s, multipath_sigma_m, multipath_tau_s,
  #          multipath_length_m, atmosphere_sigma_m, atmosphere_tau_s,
  #          velocity_sigma_mps, latency_s, latency_jitter_s, float_spells_per_h,
  #          float_spell_mean_s, outages_per_h, outage_mean_s, reconvergence_s,
  #          wrong_fixes_per_h, wrong_fix_offset_m, wrong_fix_mean_s,
  #          outages_s: [[start_s, end_s]], float_windows_s: [...]}
  #   camera: {depth_noise_per_m2, hole_fraction, edge_hole_fraction, edge_threshold,
  #            sun_variation, sun_elevation_deg, rgb_noise}
  #   ring_survey_sigma_m: the true collars this far (1 sigma per axis) from the site file
  battery:
    capacity_ah: 35            # 24 V 35 Ah Li-ion pack (paper)
    full_v: 29.4               # 7S open-circuit voltage, full
    empty_v: 21.0              # 7S open-circuit voltage, empty
    internal_ohm: 0.05
    idle_current_a: 6.5        # computers, both analyzers, sensors, router (about 160 W)
    drive_current_a_per_mps: 20.0  # extra current per m/s of mean track speed
    initial_state_of_charge: 1.0

server:
  address: 0.0.0.0             # all interfaces: phones join the robot's Wi-Fi
  port: 8080
  web_root: ""                 # built dashboard; empty = <binary folder>/web
  io_threads: 2
  body_limit_bytes: 65536      # largest request body accepted
  ws_queue_limit: 256          # events and replies waiting for one WebSocket client before it is closed as too slow (telemetry is conflated)
  command_reply_timeout_s: 0.5  # a command's REST reply waits this long for the loop's outcome, then 202 (the outcome follows on the WebSocket)
  ws_send_buffer_bytes: 65536  # kernel send buffer of a WebSocket: a slow phone's backlog waits where telemetry is conflated (0 = kernel default)
  telemetry_max_rate_hz: 20    # WebSocket telemetry cap in wall-clock time
  request_timeout_s: 30        # HTTP read/write timeout
  max_connections: 128         # open HTTP + WebSocket connections; more are closed as soon as accepted
  host_names: [localhost, wetexplorer.local]  # Host names answered besides IP addresses (DNS rebinding guard)
  # HTTPS and WSS on the port instead of plain HTTP (README "TLS"): PEM files,
  # relative to this file; the login cookie is Secure then.
  tls:
    enabled: false
    certificate_file: ""         # the certificate chain, the robot's first
    private_key_file: ""
  # Logins (README "Logins and roles"). No default password: the first
  # admin comes from `wetexplorer user add NAME --role admin --password-stdin`
  # or from the one-time setup secret the server prints when it has no users.
  auth:
    session_ttl_h: 12            # a browser login lasts this long [h]
    script_token_ttl_days: 90    # a script token's life when none is asked for [days]
    max_script_token_ttl_days: 3650
    estop_requires_login: false  # false: anyone who reaches the robot can e-stop it
    password_min_length: 8
    hash_ops_limit: 2            # Argon2id passes (libsodium INTERACTIVE)
    hash_mem_limit_mib: 64       # Argon2id memory per hash [MiB]
    login_per_minute: 10         # login attempts per client address (bucket of login_burst)
    login_burst: 5
    login_failure_delay_s: 1     # wait after an account's failed login, doubling ...
    login_failure_max_delay_s: 60  # ... up to this [s]

# The scheduler (stored schedules start stored missions on the wall clock,
# in each site's time zone; see the README's mission section).
scheduler:
  tick_s: 1.0                  # how often the schedules are looked at [s]
  start_timeout_s: 30          # a requested run the robot has not started by then is recorded refused [s]

database:
  path: wetexplorer.db         # SQLite file (WAL mode)
  pose_capacity: 20000         # poses queued at most; past half of it the pose log is thinned
  science_capacity: 200000     # events, visits, gas samples, fluxes held in memory at most (also while the disk is away)
  batch_max: 5000              # records per transaction at most
  flush_interval_s: 0.2        # longest a record waits for its commit
  science_sync_full: true      # fsync commits that carry science records (a power cut loses none acknowledged)
  retry_initial_s: 0.2         # first wait after a failed commit, doubled up to retry_max_s
  retry_max_s: 5.0
  busy_timeout_ms: 1000        # wait for another process's write lock per attempt
  max_size_mb: 0               # cap on the file's size (0 = the disk's size); reaching it counts as a full disk
  pose_full_rate_days: 30      # poses older than this are thinned (0 = keep every pose); science is never thinned
  pose_keep_every: 10          # ... keeping every 10th
  maintenance_interval_s: 3600 # how often the writer thins old poses and vacuums incrementally
  on_fault: continue           # database unwritable: continue (science held in memory) or abort (stop sampling, chamber up)

logging:
  level: info                  # trace, debug, info, warn, error, off
