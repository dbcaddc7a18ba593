# `wetexplorer simulate --json` through its real interface: the same seed
# twice gives the same trajectory hash, another seed a different one, and
# every field the issue names is there. Run by ctest with -DBIN and -DCONFIG.
include("${CMAKE_CURRENT_LIST_DIR}/json_fields.cmake")

function(simulate seed out)
  execute_process(
    COMMAND "${BIN}" simulate --config "${CONFIG}" --profile outdoor --seed ${seed}
            --route loop7m --duration 120 --json
    OUTPUT_VARIABLE json RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "simulate --seed ${seed} exited with ${rc}")
  endif()
  set(${out} "${json}" PARENT_SCOPE)
endfunction()

simulate(1 a)
simulate(1 b)
simulate(2 c)
require_json_fields("${a}" "simulate --json" sim_seconds wall_seconds realtime_factor collisions
                    distance_m trajectory_sha256)
string(JSON hash_a GET "${a}" trajectory_sha256)
string(JSON hash_b GET "${b}" trajectory_sha256)
string(JSON hash_c GET "${c}" trajectory_sha256)
string(JSON sim_s GET "${a}" sim_seconds)
string(JSON collisions GET "${a}" collisions)
if(NOT hash_a STREQUAL hash_b)
  message(FATAL_ERROR "same seed, different trajectories: ${hash_a} vs ${hash_b}")
endif()
if(hash_a STREQUAL hash_c)
  message(FATAL_ERROR "seeds 1 and 2 gave the same trajectory ${hash_a}")
endif()
if(NOT sim_s EQUAL 120)
  message(FATAL_ERROR "expected 120 simulated seconds, got ${sim_s}")
endif()
if(NOT collisions EQUAL 0)
  message(FATAL_ERROR "loop7m on the demo site should be collision-free, got ${collisions}")
endif()
message(STATUS "simulate: hash ${hash_a} (seed 1, twice), ${hash_c} (seed 2)")
