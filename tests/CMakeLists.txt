include(GoogleTest)

we_test(time_test SOURCES time/periodic_executor_test.cpp DEPS we_time)
we_test(geometry_test SOURCES geometry/geodesy_test.cpp geometry/frames_tree_test.cpp DEPS we_geometry)
we_test(kinematics_test SOURCES kinematics/tracked_kinematics_test.cpp DEPS we_kinematics)
we_test(mapping_test SOURCES mapping/costmap_test.cpp DEPS we_mapping)
we_test(control_test SOURCES control/regulated_pure_pursuit_test.cpp control/velocity_loop_test.cpp
  control/tcp_aligner_test.cpp DEPS we_control)
we_test(planning_test SOURCES planning/hybrid_a_star_test.cpp planning/path_collision_test.cpp
  DEPS we_planning we_config we_sim)
we_test(gas_test SOURCES gas/flux_test.cpp gas/flux_steps_test.cpp DEPS we_gas we_cli)
add_test(NAME cli.flux_rejects_a_corrupt_file
  COMMAND wetexplorer flux "${PROJECT_SOURCE_DIR}/README.md" --start 2022-01-01T00:00:00Z --duration 10
          --area-cm2 300 --volume-l 6)
set_tests_properties(cli.flux_rejects_a_corrupt_file PROPERTIES WILL_FAIL TRUE)
add_test(NAME cli.flux_goflux_reading_on_the_li7810_closure
  COMMAND "${CMAKE_COMMAND}" -DBIN=$<TARGET_FILE:wetexplorer>
          -DDATA=${PROJECT_SOURCE_DIR}/../shared/data
          -P "${CMAKE_CURRENT_SOURCE_DIR}/cli/flux_check.cmake")
we_test(localization_test SOURCES localization/ukf_test.cpp localization/localization_test.cpp
  localization/attitude_filter_test.cpp
  DEPS we_localization)
we_test(drivers_test SOURCES drivers/gnss_decoder_test.cpp DEPS we_drivers)
add_test(NAME cli.gnss_decode_unreadable_file_fails COMMAND wetexplorer gnss decode /nonexistent/capture.ubx)
set_tests_properties(cli.gnss_decode_unreadable_file_fails PROPERTIES WILL_FAIL TRUE)
we_test(perception_test SOURCES perception/registration_test.cpp perception/ring_pose_test.cpp
  perception/depth_projection_test.cpp perception/yolo_seg_test.cpp
  DEPS we_perception we_sim)
add_test(NAME cli.register_rejects_an_unreadable_cloud
  COMMAND wetexplorer register --source "${PROJECT_SOURCE_DIR}/README.md" --target /nonexistent.pcd)
set_tests_properties(cli.register_rejects_an_unreadable_cloud PROPERTIES WILL_FAIL TRUE)
set(WE_BUNNY "${PROJECT_SOURCE_DIR}/../shared/data/pointcloud/pcl")
if(EXISTS "${WE_BUNNY}/bun0.pcd")
  # Bounds around the folder README's ground truths: rotation entries
  # +-0.05, translation +-5 mm for the bunny and +-0.1 m for the office.
  add_test(NAME cli.register_the_pcl_bunny_pair
    COMMAND "${CMAKE_COMMAND}" -DBIN=$<TARGET_FILE:wetexplorer>
            -DSOURCE=${WE_BUNNY}/bun0.pcd -DTARGET=${WE_BUNNY}/bun4.pcd -DMIN_OVERLAP=0.5
            "-DBOUNDS=0,0:0.775:0.875 0,2:-0.615:-0.515 0,3:0.0323:0.0423 1,3:-0.005:0.005 2,3:0.0333:0.0433"
            -P "${CMAKE_CURRENT_SOURCE_DIR}/cli/register_check.cmake")
  add_test(NAME cli.register_the_office_keypoint_pair
    COMMAND "${CMAKE_COMMAND}" -DBIN=$<TARGET_FILE:wetexplorer>
            -DSOURCE=${WE_BUNNY}/office1_keypoints.pcd -DTARGET=${WE_BUNNY}/office2_keypoints.pcd
            "-DARGS=--voxel 0.3" -DMIN_OVERLAP=0.3
            "-DBOUNDS=0,0:-0.745:-0.645 1,0:0.669:0.769 0,3:-3.735:-3.535 1,3:-2.487:-2.287 2,3:0.678:0.878"
            -P "${CMAKE_CURRENT_SOURCE_DIR}/cli/register_check.cmake")
endif()
# Every include of robot/, db/, server/ and cli/ points the way README "Layout" allows.
add_test(NAME layout.layers
  COMMAND python3 "${CMAKE_CURRENT_SOURCE_DIR}/layout/check_layers.py" "${PROJECT_SOURCE_DIR}")
we_test(config_test SOURCES config/config_test.cpp DEPS we_config we_server)
we_test(db_test SOURCES db/database_test.cpp db/record_writer_test.cpp db/dataset_export_test.cpp
  db/backup_test.cpp db/history_repository_test.cpp
  db/user_repository_test.cpp db/schedule_repository_test.cpp DEPS we_db we_mission SQLite::SQLite3 nlohmann_json::nlohmann_json)
we_test(db_crash_test SOURCES db/crash_safety_test.cpp DEPS we_db)
add_test(NAME cli.export_and_backup_on_a_fresh_database
  COMMAND "${CMAKE_COMMAND}" -DBIN=$<TARGET_FILE:wetexplorer> -DDIR=${CMAKE_CURRENT_BINARY_DIR}/cli_export
          -P "${CMAKE_CURRENT_SOURCE_DIR}/cli/export_check.cmake")
we_test(runtime_test SOURCES runtime/robot_test.cpp runtime/ring_perception_test.cpp
  runtime/motion_output_test.cpp runtime/telemetry_builder_test.cpp
  runtime/localization_pipeline_test.cpp runtime/navigation_test.cpp runtime/mission_test.cpp
  DEPS we_runtime we_sim we_config we_db)
# Faults injected into short missions on the twin, a real SQLite file each.
we_test(fault_injection_test SOURCES runtime/fault_injection_test.cpp DEPS we_cli)
we_test(mission_test SOURCES mission/mission_executive_test.cpp mission/schedule_test.cpp
  mission/ring_order_test.cpp DEPS we_mission)
we_test(lift_test SOURCES lift/lift_test.cpp DEPS we_lift we_sim)
we_test(sim_test SOURCES sim/chamber_gas_test.cpp sim/twin_sensors_test.cpp sim/twin_fidelity_test.cpp sim/twin_world_test.cpp sim/scene_renderer_test.cpp
  DEPS we_sim we_drivers)
we_test(server_integration_test SOURCES integration/server_integration_test.cpp
  DEPS we_server we_sim SQLite::SQLite3 Boost::system Boost::headers nlohmann_json::nlohmann_json
       PNG::PNG)
target_compile_definitions(server_integration_test PRIVATE WE_BUILD_DIR="${CMAKE_BINARY_DIR}")
we_test(schedule_service_test SOURCES integration/schedule_service_test.cpp DEPS we_server)
# The Docker run stage's package list (derived from the binary) is enough to
# start it: a bookworm chroot of exactly that list runs --version and serve.
add_test(NAME deploy.runtime_packages_start_the_binary_in_a_chroot
  COMMAND "${PROJECT_SOURCE_DIR}/scripts/check-runtime-chroot.sh" $<TARGET_FILE:wetexplorer>)
set_tests_properties(deploy.runtime_packages_start_the_binary_in_a_chroot
  PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 900)
we_test(auth_integration_test SOURCES integration/auth_integration_test.cpp
  integration/websocket_protocol_test.cpp integration/command_outcome_test.cpp
  integration/openapi_test.cpp integration/site_routes_test.cpp integration/tls_test.cpp
  DEPS we_server we_sim SQLite::SQLite3 Boost::system Boost::headers nlohmann_json::nlohmann_json
       OpenSSL::SSL)
target_compile_definitions(auth_integration_test PRIVATE WE_BUILD_DIR="${CMAKE_BINARY_DIR}")
we_test(server_auth_test SOURCES server/credentials_test.cpp server/login_throttle_test.cpp
  server/access_test.cpp server/job_queue_test.cpp server/telemetry_hub_test.cpp DEPS we_api)

if(WE_BUILD_WEB)
  find_program(WE_NODE node)
  we_require(WE_NODE nodejs "Node.js (browser test)")
  find_program(WE_CHROMIUM NAMES chromium chromium-browser)
  we_require(WE_CHROMIUM chromium "Debian's chromium (browser test)")
  add_test(NAME browser.dashboard_shows_moving_robot
    COMMAND "${WE_NODE}" "${CMAKE_CURRENT_SOURCE_DIR}/browser/dashboard_test.mjs"
            --binary "$<TARGET_FILE:wetexplorer>" --config "${PROJECT_SOURCE_DIR}/config/wetexplorer.yaml"
            --chromium "${WE_CHROMIUM}" --out "${CMAKE_BINARY_DIR}/browser"
    WORKING_DIRECTORY "${PROJECT_SOURCE_DIR}/web")
  set_tests_properties(browser.dashboard_shows_moving_robot PROPERTIES TIMEOUT 120)
endif()

if(WE_BUILD_BENCH)
  add_executable(planning_bench bench/planning_bench.cpp)
  target_compile_options(planning_bench PRIVATE ${WE_WARNINGS})
  target_link_libraries(planning_bench PRIVATE we_planning we_sim we_config benchmark::benchmark)
  add_executable(navigation_bench bench/navigation_bench.cpp)
  target_compile_options(navigation_bench PRIVATE ${WE_WARNINGS})
  target_link_libraries(navigation_bench PRIVATE we_control we_planning we_config benchmark::benchmark)
  set_target_properties(navigation_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/bench")
  add_test(NAME bench.navigation_bench_smoke COMMAND navigation_bench --benchmark_min_time=0.01)
  set_tests_properties(bench.navigation_bench_smoke PROPERTIES
    ENVIRONMENT "WETEXPLORER_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
  add_executable(flux_bench bench/flux_bench.cpp)
  target_compile_options(flux_bench PRIVATE ${WE_WARNINGS})
  target_link_libraries(flux_bench PRIVATE we_gas benchmark::benchmark)
  set_target_properties(flux_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/bench")
  add_test(NAME bench.flux_bench_smoke COMMAND flux_bench --benchmark_min_time=0.01)
  add_executable(storage_bench bench/storage_bench.cpp)
  target_compile_options(storage_bench PRIVATE ${WE_WARNINGS})
  target_link_libraries(storage_bench PRIVATE we_db benchmark::benchmark)
  set_target_properties(storage_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/bench")
  add_test(NAME bench.storage_bench_smoke COMMAND storage_bench --benchmark_filter=BM_WriterBatchedInserts/0)
  add_executable(storage_crash_bench bench/storage_crash_bench.cpp)
  target_compile_options(storage_crash_bench PRIVATE ${WE_WARNINGS})
  target_link_libraries(storage_crash_bench PRIVATE we_db)
  set_target_properties(storage_crash_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/bench")
  # Run by hand (needs wrk and nginx-light): not a ctest.
  add_executable(load_bench bench/load_bench.cpp)
  target_compile_options(load_bench PRIVATE ${WE_WARNINGS})
  target_link_libraries(load_bench PRIVATE we_server CLI11::CLI11 spdlog::spdlog Boost::system
                        Boost::headers nlohmann_json::nlohmann_json)
  set_target_properties(load_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/bench")
  add_executable(twin_bench bench/twin_bench.cpp)
  target_compile_options(twin_bench PRIVATE ${WE_WARNINGS})
  target_link_libraries(twin_bench PRIVATE we_sim we_config benchmark::benchmark)
  set_target_properties(twin_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/bench")
  add_test(NAME bench.twin_bench_smoke COMMAND twin_bench --benchmark_min_time=0.01)
  set_tests_properties(bench.twin_bench_smoke PROPERTIES
    ENVIRONMENT "WETEXPLORER_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
  add_test(NAME cli.simulate_is_deterministic
    COMMAND "${CMAKE_COMMAND}" -DBIN=$<TARGET_FILE:wetexplorer>
            -DCONFIG=${PROJECT_SOURCE_DIR}/config/wetexplorer.yaml
            -P "${CMAKE_CURRENT_SOURCE_DIR}/cli/simulate_check.cmake")
  add_test(NAME cli.simulate_mission_runs_and_stores_a_mission
    COMMAND "${CMAKE_COMMAND}" -DBIN=$<TARGET_FILE:wetexplorer>
            -DCONFIG=${PROJECT_SOURCE_DIR}/config/wetexplorer.yaml
            -DWORK=${CMAKE_CURRENT_BINARY_DIR}/mission_check
            -P "${CMAKE_CURRENT_SOURCE_DIR}/cli/mission_check.cmake")
  set_tests_properties(cli.simulate_mission_runs_and_stores_a_mission PROPERTIES TIMEOUT 300)
  # The shipped fault drill on the demo site's six rings (every rule met,
  # figures checked) and a file that is no fault schedule (exit 2, named).
  add_test(NAME cli.simulate_mission_meets_every_rule_of_the_fault_drill
    COMMAND "${CMAKE_COMMAND}" -DBIN=$<TARGET_FILE:wetexplorer>
            -DCONFIG=${PROJECT_SOURCE_DIR}/config/wetexplorer.yaml
            -DDRILL=${PROJECT_SOURCE_DIR}/config/faults/drill.yaml
            -DBAD=${PROJECT_SOURCE_DIR}/config/sites/demo.yaml
            -P "${CMAKE_CURRENT_SOURCE_DIR}/cli/fault_drill_check.cmake")
  set_tests_properties(cli.simulate_mission_meets_every_rule_of_the_fault_drill PROPERTIES TIMEOUT 300)
  add_test(NAME bench.wetexplorer_bench_navigation_smoke
    COMMAND "${CMAKE_COMMAND}" -DBIN=$<TARGET_FILE:wetexplorer>
            -DCONFIG=${PROJECT_SOURCE_DIR}/config/wetexplorer.yaml
            -P "${CMAKE_CURRENT_SOURCE_DIR}/cli/navigation_check.cmake")
  set_tests_properties(bench.wetexplorer_bench_navigation_smoke PROPERTIES TIMEOUT 300)
  add_executable(perception_bench bench/perception_bench.cpp)
  target_compile_options(perception_bench PRIVATE ${WE_WARNINGS})
  target_link_libraries(perception_bench PRIVATE we_perception we_sim we_config benchmark::benchmark)
  set_target_properties(perception_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/bench")
  add_test(NAME bench.perception_bench_smoke COMMAND perception_bench --benchmark_min_time=0.01)
  set_tests_properties(bench.perception_bench_smoke PROPERTIES
    ENVIRONMENT "WETEXPLORER_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
  add_executable(ukf_bench bench/ukf_bench.cpp)
  target_compile_options(ukf_bench PRIVATE ${WE_WARNINGS})
  target_link_libraries(ukf_bench PRIVATE we_localization benchmark::benchmark)
  set_target_properties(ukf_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/bench")
  add_test(NAME bench.ukf_bench_smoke COMMAND ukf_bench --benchmark_min_time=0.01)
  set_target_properties(planning_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/bench")
  # A short run keeps the benchmark building and working; real numbers come
  # from running it alone (see README, Benchmarks).
  add_test(NAME bench.planning_bench_smoke
    COMMAND planning_bench --benchmark_min_time=0.01 --benchmark_filter=Inflate|Grid
    WORKING_DIRECTORY "${PROJECT_SOURCE_DIR}")
  set(WE_BENCH_CHECK -DBIN=$<TARGET_FILE:wetexplorer> -P "${CMAKE_CURRENT_SOURCE_DIR}/cli/bench_check.cmake")
  set(WE_CONFIG "${PROJECT_SOURCE_DIR}/config/wetexplorer.yaml")
  add_test(NAME bench.wetexplorer_bench_localization_smoke
    COMMAND "${CMAKE_COMMAND}" -DKIND=localization
            "-DARGS=bench;localization;--json;--runs;1;--duration;20;--config;${WE_CONFIG}"
            ${WE_BENCH_CHECK})
  set_tests_properties(bench.wetexplorer_bench_localization_smoke PROPERTIES TIMEOUT 120)
  # Turns on the spot, without RTK: the route and profile options reach the run.
  add_test(NAME bench.wetexplorer_bench_localization_grid_indoor_smoke
    COMMAND "${CMAKE_COMMAND}" -DKIND=localization_indoor
            "-DARGS=bench;localization;--json;--runs;1;--duration;10;--route;grid5m;--profile;indoor;--config;${WE_CONFIG}"
            ${WE_BENCH_CHECK})
  set_tests_properties(bench.wetexplorer_bench_localization_grid_indoor_smoke PROPERTIES TIMEOUT 120)
  add_test(NAME cli.bench_localization_rejects_an_unknown_route
    COMMAND wetexplorer bench localization --route figure8)
  set_tests_properties(cli.bench_localization_rejects_an_unknown_route PROPERTIES WILL_FAIL TRUE)
  add_test(NAME bench.wetexplorer_bench_registration_smoke
    COMMAND "${CMAKE_COMMAND}" -DKIND=registration
            "-DARGS=bench;registration;--json;--setups;2;--runs;1;--config;${WE_CONFIG}"
            ${WE_BENCH_CHECK})
  set_tests_properties(bench.wetexplorer_bench_registration_smoke PROPERTIES TIMEOUT 120)
  add_test(NAME bench.wetexplorer_bench_planning_smoke
    COMMAND "${CMAKE_COMMAND}" -DKIND=planning
            "-DARGS=bench;planning;--json;--pairs;2;--ompl-budget-s;0.05;--config;${WE_CONFIG}"
            ${WE_BENCH_CHECK})
  set_tests_properties(bench.wetexplorer_bench_planning_smoke PROPERTIES TIMEOUT 300)
  # Closures on the twin's chamber through the robot's flux analysis.
  add_test(NAME bench.wetexplorer_bench_flux_smoke
    COMMAND "${CMAKE_COMMAND}" -DKIND=flux
            "-DARGS=bench;flux;--json;--closures;60;--config;${WE_CONFIG}"
            ${WE_BENCH_CHECK})
  set_tests_properties(bench.wetexplorer_bench_flux_smoke PROPERTIES TIMEOUT 120)
  # Two short outdoor missions of two rings each, graded against the true rings.
  add_test(NAME bench.wetexplorer_bench_mission_smoke
    COMMAND "${CMAKE_COMMAND}" -DKIND=mission
            "-DARGS=bench;mission;--json;--missions;2;--rings;2;--closure-s;60;--config;${WE_CONFIG}"
            ${WE_BENCH_CHECK})
  set_tests_properties(bench.wetexplorer_bench_mission_smoke PROPERTIES TIMEOUT 300)
  add_test(NAME cli.bench_mission_rejects_an_unknown_profile
    COMMAND wetexplorer bench mission --profile lunar --missions 1)
  set_tests_properties(cli.bench_mission_rejects_an_unknown_profile PROPERTIES WILL_FAIL TRUE)
endif()
