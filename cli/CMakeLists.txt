# The command line: `wetexplorer serve` and the offline subcommands (flux,
# gnss, register, simulate, mission, bench, db, user, token). Only these
# link the benchmark harnesses and the offline tools.
we_library(we_cli
  SOURCES bench_commands.cpp flux_command.cpp licor_json.cpp gnss_command.cpp db_commands.cpp
          simulate_command.cpp mission_command.cpp mission_db.cpp fault_command.cpp register_command.cpp
          user_commands.cpp
  PUBLIC we_server we_benchmarks we_perception we_gas we_drivers we_planning
  PRIVATE nlohmann_json::nlohmann_json spdlog::spdlog OpenSSL::Crypto we_dep_sodium)

add_executable(wetexplorer main.cpp)
target_compile_options(wetexplorer PRIVATE ${WE_WARNINGS})
target_link_libraries(wetexplorer PRIVATE we_cli CLI11::CLI11 spdlog::spdlog)
