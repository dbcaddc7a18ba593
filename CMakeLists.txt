cmake_minimum_required(VERSION 3.25)
project(wetexplorer VERSION 0.1.0 LANGUAGES CXX)

# ---------------------------------------------------------------------------
# Options
option(WE_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(WE_BUILD_TESTS "Build the unit, integration and browser tests" ON)
option(WE_BUILD_BENCH "Build the benchmarks under tests/bench" ON)
option(WE_BUILD_WEB "Build the dashboard with npm (needs web/node_modules)" ON)
option(WE_FUZZ "Build the libFuzzer targets under tests/fuzz (Clang; scripts/fuzz.sh)" OFF)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

find_program(WE_CCACHE ccache)
if(WE_CCACHE)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${WE_CCACHE}")
endif()

if(WE_SANITIZE)
  # GCC 12's -Wmaybe-uninitialized fires falsely on Boost.Beast's parser once
  # the sanitizers change inlining (boost::optional in basic_parser.hpp).
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined
                      -Wno-maybe-uninitialized)
  add_link_options(-fsanitize=address,undefined)
  # Eigen switches to its own aligned allocator under ASan, while Debian's
  # PCL was built with glibc's (16-byte aligned) malloc: a cloud allocated in
  # libpcl and freed here would then go to the wrong free. Keep glibc's.
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
endif()

if(WE_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "WE_FUZZ needs Clang for libFuzzer (CXX=clang++-14; got "
                        "${CMAKE_CXX_COMPILER_ID})")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(WeDependencies)
include(WeTargets)

# Everything lands in one folder so the binary finds web/ beside it.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}")

enable_testing()

# Core (no sockets, no SQL, no JSON); dependencies point one way, top to bottom.
add_subdirectory(robot)
add_subdirectory(db)
add_subdirectory(server)
add_subdirectory(cli)
if(WE_BUILD_WEB)
  add_subdirectory(web)
endif()
if(WE_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(WE_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
