# `wetexplorer register --json` on a shared PCL pair: converged, an overlap
# at least MIN_OVERLAP, and each listed entry of the transform within its
# bounds around the pair's published ground truth. BOUNDS is a list of
# "row,col:low:high" separated by spaces; ARGS, extra options, likewise.
# Run by ctest with -DBIN -DSOURCE -DTARGET -DARGS -DMIN_OVERLAP -DBOUNDS.
cmake_minimum_required(VERSION 3.25)
separate_arguments(args UNIX_COMMAND "${ARGS}")
separate_arguments(bounds UNIX_COMMAND "${BOUNDS}")
execute_process(COMMAND "${BIN}" register --source "${SOURCE}" --target "${TARGET}" ${args} --json
                OUTPUT_VARIABLE json RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "register exited with ${rc}: ${json}")
endif()
string(JSON converged GET "${json}" converged)
string(JSON overlap GET "${json}" overlap)
if(NOT converged OR overlap LESS MIN_OVERLAP)
  message(FATAL_ERROR "converged ${converged}, overlap ${overlap} (at least ${MIN_OVERLAP})")
endif()
foreach(bound ${bounds})
  string(REPLACE ":" ";" parts "${bound}")
  list(GET parts 0 cell)
  list(GET parts 1 low)
  list(GET parts 2 high)
  string(REPLACE "," ";" rc_list "${cell}")
  list(GET rc_list 0 row)
  list(GET rc_list 1 col)
  string(JSON v GET "${json}" transform ${row} ${col})
  if(v LESS low OR v GREATER high)
    message(FATAL_ERROR "T(${row},${col}) = ${v}, outside [${low}, ${high}]: ${json}")
  endif()
endforeach()
message(STATUS "converged, overlap ${overlap}, every bounded entry within its ground truth")
