# `wetexplorer simulate mission --json --db` through its real interface:
# two rings on the demo site, each sealed and sampled, no contact, every
# field the issue names, and the whole run in the database file (read back
# with `wetexplorer export`). Run by ctest with -DBIN, -DCONFIG and -DWORK.
include("${CMAKE_CURRENT_LIST_DIR}/json_fields.cmake")

file(REMOVE_RECURSE "${WORK}")
file(MAKE_DIRECTORY "${WORK}")
set(db "${WORK}/mission.db")
execute_process(
  COMMAND "${BIN}" simulate mission --config "${CONFIG}" --profile outdoor --rings 2 --seed 1
          --closure-s 90 --db "${db}" --json
  OUTPUT_VARIABLE json ERROR_VARIABLE err RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "simulate mission exited with ${rc}: ${err}\n${json}")
endif()
require_json_fields("${json}" "simulate mission --json" status rings sealed collisions
                    no_go_entries sim_seconds wall_seconds realtime_factor battery_used_wh)
string(JSON status GET "${json}" status)
string(JSON sealed GET "${json}" sealed)
string(JSON collisions GET "${json}" collisions)
string(JSON no_go GET "${json}" no_go_entries)
string(JSON n LENGTH "${json}" rings)
string(JSON wh GET "${json}" battery_used_wh)
if(NOT status STREQUAL "completed" OR NOT n EQUAL 2 OR NOT sealed EQUAL 2)
  message(FATAL_ERROR "expected a completed run with 2 rings sealed: ${json}")
endif()
if(NOT collisions EQUAL 0 OR NOT no_go EQUAL 0)
  message(FATAL_ERROR "contacts or no-go entries on the demo site: ${json}")
endif()
if(NOT wh GREATER 1)
  message(FATAL_ERROR "a mission of ${n} rings cannot use ${wh} Wh: ${json}")
endif()
foreach(i RANGE 1)
  string(JSON ring GET "${json}" rings ${i})
  require_json_fields("${ring}" "rings[${i}]" ring reached staging_time_s targeting
                      placement_error_mm sealed attempts fluxes)
  string(JSON place GET "${ring}" placement_error_mm)
  string(JSON targeting GET "${ring}" targeting)
  if(place GREATER 10 OR NOT targeting STREQUAL "registered")
    message(FATAL_ERROR "rings[${i}] placed ${place} mm off by ${targeting}: ${ring}")
  endif()
endforeach()

execute_process(COMMAND "${BIN}" export --db "${db}" --format json -o -
                OUTPUT_VARIABLE runs RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "export of ${db} exited with ${rc}")
endif()
string(JSON run_status GET "${runs}" runs 0 status)
string(JSON visits LENGTH "${runs}" runs 0 visits)
string(JSON fluxes LENGTH "${runs}" runs 0 visits 1 fluxes)
string(JSON attempt GET "${runs}" runs 0 visits 0 attempt)
if(NOT run_status STREQUAL "completed" OR NOT visits EQUAL 2 OR NOT fluxes EQUAL 6
   OR NOT attempt EQUAL 1)
  message(FATAL_ERROR "the stored run is not the one simulated: ${run_status}, ${visits} visits, "
                      "${fluxes} fluxes, attempt ${attempt}")
endif()
string(JSON rtf GET "${json}" realtime_factor)
message(STATUS "simulate mission: 2 rings sealed, ${rtf}x real time, stored and exported")
