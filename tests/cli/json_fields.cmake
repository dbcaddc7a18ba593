# require_json_fields(JSON WHAT FIELD...): stops the check with WHAT and the
# JSON when any top-level FIELD is missing. Included by the CLI checks.
function(require_json_fields json what)
  foreach(field ${ARGN})
    string(JSON value ERROR_VARIABLE err GET "${json}" ${field})
    if(err)
      message(FATAL_ERROR "${what} has no '${field}': ${json}")
    endif()
  endforeach()
endfunction()
