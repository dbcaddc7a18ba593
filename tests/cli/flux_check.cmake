# `wetexplorer flux` through its real interface. A word it does not know
# for --hm is refused with exit code 2 and a message naming it; on the
# shared LI-7810 closure (when ../shared/data is there) the JSON carries
# goFlux's reading within 0.1 % of goFlux 0.2.1's HM flux (1.6161), on the
# 181 rows of goFlux's whole-second window (180 on the exact clock), with
# LI-COR's reading beside it. Run by ctest with -DBIN and -DDATA.
cmake_minimum_required(VERSION 3.25)
execute_process(COMMAND "${BIN}" flux "${DATA}/goflux/LI7810.data" --hm hutchinson
                RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_QUIET)
if(NOT rc EQUAL 2 OR NOT err MATCHES "--hm: expected goflux or licor \\(got 'hutchinson'\\)")
  message(FATAL_ERROR "--hm hutchinson: exit ${rc}, '${err}'")
endif()
if(NOT EXISTS "${DATA}/goflux/LI7810.data")
  message(STATUS "no ${DATA}/goflux (shared data): only the refusal was checked")
  return()
endif()
foreach(clock whole-second exact)
  execute_process(
    COMMAND "${BIN}" flux "${DATA}/goflux/LI7810.data" --start 2022-12-05T08:39:31Z --duration 190
            --dead-band 10 --area-cm2 324 --volume-l 6.0 --clock ${clock} --json
    OUTPUT_VARIABLE json RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "flux --clock ${clock} exited with ${rc}")
  endif()
  string(JSON closure GET "${json}" closures 0)
  string(JSON gas GET "${closure}" gas)
  string(JSON n GET "${closure}" n)
  string(JSON method GET "${closure}" hm method)
  string(JSON hm GET "${closure}" hm flux)
  string(JSON goflux GET "${closure}" hm_goflux flux)
  string(JSON licor GET "${closure}" hm_licor flux)
  string(JSON best GET "${closure}" best)
  if(NOT gas STREQUAL "co2" OR NOT method STREQUAL "goflux" OR NOT hm STREQUAL goflux)
    message(FATAL_ERROR "${clock}: gas ${gas}, hm method ${method}, hm ${hm} vs goflux ${goflux}")
  endif()
  if(clock STREQUAL "whole-second")
    if(NOT n EQUAL 181 OR hm LESS 1.61448 OR hm GREATER 1.61772 OR NOT best STREQUAL "hm")
      message(FATAL_ERROR "whole-second: n ${n}, HM ${hm} (goFlux 1.6161 +- 0.1 %), best ${best}")
    endif()
    if(licor LESS 1.69 OR licor GREATER 1.72)
      message(FATAL_ERROR "LI-COR's reading ${licor}, expected about 1.704")
    endif()
    message(STATUS "goFlux reading ${hm} (goFlux 1.6161), LI-COR reading ${licor}, n ${n}")
  elseif(NOT n EQUAL 180)
    message(FATAL_ERROR "exact clock: n ${n}, expected 180 (the last row's sub-second offset)")
  endif()
endforeach()
