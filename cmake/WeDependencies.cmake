# find_package for every dependency of DESIGN.md section 2. A missing package
# stops the configure step and names the Debian package that provides it.

macro(we_require found_var debian_pkg what)
  if(NOT ${found_var})
    message(FATAL_ERROR
      "WetExplorer needs ${what}: install the Debian package '${debian_pkg}' "
      "(or run scripts/install-deps.sh, which installs everything).")
  endif()
endmacro()

find_package(Eigen3 3.4 QUIET NO_MODULE)
we_require(Eigen3_FOUND libeigen3-dev "Eigen 3.4 (math, UKF)")

find_package(ompl QUIET)
we_require(ompl_FOUND libompl-dev "OMPL 1.5 (Reeds-Shepp, sampling planners)")
add_library(we_dep_ompl INTERFACE)
target_include_directories(we_dep_ompl SYSTEM INTERFACE ${OMPL_INCLUDE_DIRS})
target_link_libraries(we_dep_ompl INTERFACE ${OMPL_LIBRARIES})

# Debian's VTK (pulled in by PCL's io) was built with MPI and names the
# MPI::MPI_C target in its link interface: find MPI first so it exists.
enable_language(C)  # FindMPI probes MPI::MPI_C with the C compiler
find_package(MPI QUIET COMPONENTS C)
find_package(PCL 1.13 QUIET COMPONENTS common io kdtree search filters features registration sample_consensus)
we_require(PCL_FOUND libpcl-dev "PCL 1.13 (point clouds, registration)")
add_library(we_dep_pcl INTERFACE)
target_include_directories(we_dep_pcl SYSTEM INTERFACE ${PCL_INCLUDE_DIRS})
target_link_libraries(we_dep_pcl INTERFACE ${PCL_LIBRARIES})

# Header-only; Debian's package ships no CMake config.
find_path(WE_NANOFLANN_INCLUDE nanoflann.hpp)
we_require(WE_NANOFLANN_INCLUDE libnanoflann-dev "nanoflann (fast k-d tree for ICP)")
add_library(we_dep_nanoflann INTERFACE)
target_include_directories(we_dep_nanoflann SYSTEM INTERFACE ${WE_NANOFLANN_INCLUDE})

find_package(OpenCV 4 QUIET COMPONENTS core imgproc imgcodecs dnn)
we_require(OpenCV_FOUND libopencv-dev "OpenCV 4 (images, DNN, distance transform)")
add_library(we_dep_opencv INTERFACE)
target_include_directories(we_dep_opencv SYSTEM INTERFACE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(we_dep_opencv INTERFACE ${OpenCV_LIBS})

find_package(Boost 1.74 QUIET COMPONENTS system)
we_require(Boost_FOUND "libboost-dev libboost-system-dev" "Boost 1.74 Asio + Beast")

find_package(nlohmann_json 3.11 QUIET)
we_require(nlohmann_json_FOUND nlohmann-json3-dev "nlohmann-json 3.11 (API JSON)")

find_package(SQLite3 QUIET)
we_require(SQLite3_FOUND libsqlite3-dev "SQLite 3 (embedded store)")

list(APPEND CMAKE_MODULE_PATH /usr/share/cmake/geographiclib)
find_package(GeographicLib QUIET)
we_require(GeographicLib_FOUND libgeographiclib-dev "GeographicLib (WGS84 <-> ENU)")
add_library(we_dep_geographiclib INTERFACE)
target_include_directories(we_dep_geographiclib SYSTEM INTERFACE ${GeographicLib_INCLUDE_DIRS})
target_link_libraries(we_dep_geographiclib INTERFACE ${GeographicLib_LIBRARIES})

find_package(yaml-cpp QUIET)
we_require(yaml-cpp_FOUND libyaml-cpp-dev "yaml-cpp (configuration)")

find_package(spdlog QUIET)
we_require(spdlog_FOUND libspdlog-dev "spdlog (logging)")

find_package(CLI11 QUIET)
we_require(CLI11_FOUND libcli11-dev "CLI11 (command line)")

find_package(OpenSSL 3 QUIET COMPONENTS Crypto SSL)
we_require(OpenSSL_FOUND libssl-dev
           "OpenSSL (libcrypto: SHA-256 of twin trajectories; libssl: the server's optional TLS)")

find_package(PNG 1.6.29 QUIET)
we_require(PNG_FOUND libpng-dev "libpng 1.6.29 (the costmap as PNG: png_image_write_to_memory)")

find_package(Threads REQUIRED)

find_package(date QUIET)
we_require(date_FOUND libhowardhinnant-date-dev "Howard Hinnant's date library (IANA time zones for schedules)")

# Debian's libsodium ships a pkg-config file and no CMake config.
find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(WE_SODIUM QUIET IMPORTED_TARGET libsodium>=1.0.18)
endif()
we_require(WE_SODIUM_FOUND libsodium-dev "libsodium 1.0.18 (Argon2id password hashes, login tokens)")
add_library(we_dep_sodium INTERFACE)
target_link_libraries(we_dep_sodium INTERFACE PkgConfig::WE_SODIUM)

if(WE_BUILD_TESTS)
  find_package(GTest QUIET)
  we_require(GTest_FOUND "libgtest-dev libgmock-dev" "GoogleTest")
endif()
if(WE_BUILD_BENCH)
  find_package(benchmark QUIET)
  we_require(benchmark_FOUND libbenchmark-dev "Google Benchmark")
endif()
