# The robot core: no sockets, no SQL, no JSON. One target per part; each
# links only the parts below it. Parts whose code arrives with a later issue
# are INTERFACE targets that already carry their dependencies.

# Header-only helpers every part may use (validation messages).
we_library(we_common)

we_library(we_geometry
  SOURCES geometry/pose.cpp geometry/frames_tree.cpp geometry/geodesy.cpp geometry/polygon.cpp
  PUBLIC Eigen3::Eigen we_common
  PRIVATE we_dep_geographiclib)

we_library(we_time
  SOURCES time/clock.cpp time/periodic_executor.cpp
  PUBLIC Threads::Threads we_common)

we_library(we_kinematics
  SOURCES kinematics/tracked_kinematics.cpp
  PUBLIC we_geometry)

we_library(we_site
  SOURCES site/site.cpp site/collar_model.cpp
  PUBLIC we_geometry)

we_library(we_hal PUBLIC we_time)

# Drivers for the real devices (byte-level protocols; no I/O of their own).
we_library(we_drivers
  SOURCES hal/drivers/gnss_decoder.cpp
  PUBLIC we_hal)



we_library(we_mapping
  SOURCES mapping/footprint.cpp mapping/costmap.cpp mapping/footprint_checker.cpp
  PUBLIC we_site
  PRIVATE we_dep_opencv)

we_library(we_planning
  SOURCES planning/path.cpp planning/obstacle_heuristic.cpp planning/steering_curve.cpp planning/hybrid_a_star.cpp
          planning/smoother.cpp planning/staging.cpp planning/ompl_planner.cpp planning/planning_benchmark.cpp
  PUBLIC we_mapping
  PRIVATE we_dep_ompl)

# Controllers: the demo route's follower, Regulated Pure Pursuit on planned
# paths, the per-track velocity loop, the TCP aligner.
we_library(we_control
  SOURCES control/waypoint_follower.cpp control/regulated_pure_pursuit.cpp control/velocity_loop.cpp
          control/tcp_aligner.cpp
  PUBLIC we_kinematics we_planning)

# Plan, follow, replan, target and align: the navigator and its planning worker.
we_library(we_navigation
  SOURCES navigation/planning_service.cpp navigation/navigator.cpp
  PUBLIC we_control we_planning Threads::Threads)

we_library(we_localization
  SOURCES localization/velocity_ukf.cpp localization/position_ukf.cpp localization/odometry_3d.cpp
          localization/attitude_filter.cpp
  PUBLIC we_kinematics we_time we_hal)
# PCL and OpenCV stay in the .cpp files: the headers speak Eigen and std.
we_library(we_perception
  SOURCES perception/point_cloud.cpp perception/registration.cpp perception/ring_template.cpp
          perception/ring_detector.cpp perception/depth_projection.cpp perception/ring_pose_estimator.cpp
          perception/nearest_neighbours.cpp perception/yolo_seg.cpp
  PUBLIC we_geometry we_site we_hal
  PRIVATE we_dep_pcl we_dep_opencv we_dep_nanoflann)
# GCC 12 reports a false -Warray-bounds inside Eigen's umeyama() as PCL's SVD
# transformation estimation instantiates it (fixed-size vectors read through
# SSE loads); it is not in our code, so only this file relaxes it.
set_source_files_properties(perception/registration.cpp PROPERTIES COMPILE_OPTIONS -Wno-array-bounds)
we_library(we_lift
  SOURCES lift/lift_protocol.cpp lift/lift_controller.cpp
  PUBLIC we_time we_hal)
we_library(we_gas
  SOURCES gas/flux.cpp gas/licor_file.cpp gas/closure_csv.cpp
  PUBLIC we_time
  PRIVATE Boost::headers)
# The mission executive: the workflow as a state machine over the robot's parts.
# Schedules and time zones (the system tzdata through date-tz), alone: the
# site file's time-zone check needs it without the navigation stack.
we_library(we_schedule
  SOURCES mission/schedule.cpp
  PRIVATE date::date-tz)
we_library(we_mission
  SOURCES mission/mission_executive.cpp mission/ring_order.cpp
  PUBLIC we_navigation we_gas we_geometry we_schedule)

we_library(we_sim_faults SOURCES sim/sim_faults.cpp)
we_library(we_sim
  SOURCES sim/twin.cpp sim/site_generator.cpp sim/sim_lift.cpp sim/chamber_gas.cpp sim/sim_sensors.cpp
          sim/terrain.cpp sim/contact_monitor.cpp sim/route_runner.cpp sim/scene_renderer.cpp
          sim/frame_io.cpp
  PUBLIC we_hal we_kinematics we_site we_lift we_sim_faults
  PRIVATE we_drivers we_dep_opencv)

we_library(we_runtime
  SOURCES runtime/robot.cpp runtime/robot_handle.cpp runtime/localization_pipeline.cpp
          runtime/ring_perception.cpp runtime/outbox.cpp runtime/sampling_cycle.cpp
          runtime/sensor_intake.cpp runtime/motion_output.cpp
          runtime/telemetry_builder.cpp
  PUBLIC we_mission we_hal we_control we_navigation we_site we_kinematics we_time we_geometry we_mapping we_lift
         we_gas we_drivers we_localization we_perception)

# Site files and fault schedules, light enough for a fuzz target.
we_library(we_config_site
  SOURCES config/yaml_reader.cpp config/site_config.cpp
  PUBLIC yaml-cpp we_site we_sim_faults
  PRIVATE we_schedule)
we_library(we_config
  SOURCES config/robot_config.cpp
  PUBLIC we_config_site we_runtime we_sim we_site we_planning)

# Benchmarks that need the twin and the robot's pipelines together.
we_library(we_benchmarks
  SOURCES runtime/localization_benchmark.cpp runtime/registration_benchmark.cpp
          bench/navigation_benchmark.cpp bench/mission_simulation.cpp bench/fault_injection.cpp
          bench/flux_benchmark.cpp
  PUBLIC we_runtime we_sim we_drivers we_perception we_gas)
