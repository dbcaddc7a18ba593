# libFuzzer targets (WE_FUZZ=ON with Clang; scripts/fuzz.sh builds and runs
# them). Every project source is compiled with -fsanitize=fuzzer-no-link,
# address and undefined; each target links libFuzzer's main.
function(we_fuzz_target name)
  cmake_parse_arguments(F "" "" "DEPS" ${ARGN})
  add_executable(${name} ${name}.cpp)
  target_compile_options(${name} PRIVATE ${WE_WARNINGS})
  target_link_libraries(${name} PRIVATE ${F_DEPS})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/fuzz")
endfunction()

we_fuzz_target(gnss_decoder_fuzz DEPS we_drivers)
we_fuzz_target(lift_decoder_fuzz DEPS we_lift)
we_fuzz_target(licor_data_fuzz DEPS we_gas)
we_fuzz_target(flux_csv_fuzz DEPS we_gas)
we_fuzz_target(site_file_fuzz DEPS we_config_site)
we_fuzz_target(fault_file_fuzz DEPS we_config_site)
