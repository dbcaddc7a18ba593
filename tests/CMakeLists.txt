include(GoogleTest)

we_test(time_test SOURCES time/periodic_executor_test.cpp DEPS we_time)
we_test(geometry_test SOURCES geometry/geodesy_test.cpp geometry/frames_tree_test.cpp DEPS we_geometry)
we_test(kinematics_test SOURCES kinematics/tracked_kinematics_test.cpp DEPS we_kinematics)
we_test(config_test SOURCES config/config_test.cpp DEPS we_config we_server)
we_test(db_test SOURCES db/database_test.cpp db/record_writer_test.cpp DEPS we_db SQLite::SQLite3)
we_test(runtime_test SOURCES runtime/robot_test.cpp DEPS we_runtime we_sim we_config)
we_test(server_integration_test SOURCES integration/server_integration_test.cpp
  DEPS we_server SQLite::SQLite3 Boost::system Boost::headers nlohmann_json::nlohmann_json)
target_compile_definitions(server_integration_test PRIVATE WE_BUILD_DIR="${CMAKE_BINARY_DIR}")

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
