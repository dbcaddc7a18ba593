# `wetexplorer simulate mission --faults` through its real interface: the
# shipped drill on the demo site's six rings injects each of its five faults
# and the robot meets every rule (no driving blind, no contact, no record
# lost); a file that is no fault schedule exits 2 naming the file and the
# key. Run by ctest with -DBIN, -DCONFIG, -DDRILL and -DBAD.
execute_process(
  COMMAND "${BIN}" simulate mission --config "${CONFIG}" --profile outdoor --closure-s 30
          --faults "${DRILL}" --json
  OUTPUT_VARIABLE json ERROR_VARIABLE err RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "the drill exited with ${rc} (a rule broken or a fault not injected):\n${json}\n${err}")
endif()
string(JSON status GET "${json}" status)
string(JSON n LENGTH "${json}" faults)
if(NOT status STREQUAL "completed" OR NOT n EQUAL 5)
  message(FATAL_ERROR "expected a completed run with the drill's 5 faults (got ${status}, ${n})")
endif()
math(EXPR last "${n} - 1")
foreach(i RANGE ${last})
  string(JSON kind GET "${json}" faults ${i} kind)
  string(JSON injected GET "${json}" faults ${i} injected)
  string(JSON met GET "${json}" faults ${i} met)
  string(JSON blind GET "${json}" faults ${i} driven_blind_m)
  string(JSON contacts GET "${json}" faults ${i} contacts)
  string(JSON lost GET "${json}" faults ${i} records_lost)
  if(NOT injected OR NOT met OR NOT contacts EQUAL 0 OR NOT lost STREQUAL "")
    message(FATAL_ERROR "fault ${i} (${kind}): injected ${injected}, met ${met}, contacts ${contacts}, lost '${lost}'")
  endif()
  if(blind GREATER 0.05)
    message(FATAL_ERROR "fault ${i} (${kind}): drove ${blind} m blind (at most 0.05)")
  endif()
endforeach()

execute_process(
  COMMAND "${BIN}" simulate mission --config "${CONFIG}" --rings 1 --faults "${BAD}"
  OUTPUT_VARIABLE out ERROR_VARIABLE err RESULT_VARIABLE rc)
if(NOT rc EQUAL 2)
  message(FATAL_ERROR "a site file given as fault schedule exited with ${rc}, not 2:\n${err}")
endif()
if(NOT err MATCHES "demo.yaml" OR NOT err MATCHES "unknown key")
  message(FATAL_ERROR "the refusal names neither the file nor the key:\n${err}")
endif()
