# `wetexplorer bench navigation --json` through its real interface, on two
# short seeded missions per profile: every field the issue names is there,
# and the figures hold (loose bounds: no contact, chamber within 70 mm and
# within 10 mm of the true ring, a staging time). Run by ctest with -DBIN
# and -DCONFIG.
include("${CMAKE_CURRENT_LIST_DIR}/json_fields.cmake")

foreach(profile indoor outdoor)
  execute_process(
    COMMAND "${BIN}" bench navigation --config "${CONFIG}" --profile ${profile} --missions 2
            --seed 3 --json
    OUTPUT_VARIABLE json RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "bench navigation --profile ${profile} exited with ${rc}")
  endif()
  require_json_fields("${json}" "bench navigation --json" profile missions
                      obstacle_avoidance_success collisions no_go_entries time_to_staging_s_mean
                      tcp_error_mm_mean tcp_error_mm_sigma tcp_truth_error_mm_mean within_70mm
                      replans)
  string(JSON missions GET "${json}" missions)
  string(JSON success GET "${json}" obstacle_avoidance_success)
  string(JSON within GET "${json}" within_70mm)
  string(JSON truth GET "${json}" tcp_truth_error_mm_mean)
  string(JSON staging GET "${json}" time_to_staging_s_mean)
  if(NOT missions EQUAL 2)
    message(FATAL_ERROR "${profile}: ${missions} missions ran, expected 2")
  endif()
  if(NOT success EQUAL 1 OR NOT within EQUAL 1)
    message(FATAL_ERROR "${profile}: avoidance ${success}, within 70 mm ${within}: ${json}")
  endif()
  if(truth GREATER 10 OR staging LESS 1 OR staging GREATER 120)
    message(FATAL_ERROR "${profile}: TCP ${truth} mm from the true ring, staging ${staging} s")
  endif()
  message(STATUS "${profile}: TCP ${truth} mm from the true ring, staging pose after ${staging} s")
endforeach()
