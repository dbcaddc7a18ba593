we_library(we_db
  SOURCES database.cpp migrations.cpp site_repository.cpp record_writer.cpp dataset_export.cpp backup.cpp history_repository.cpp history_reader.cpp user_repository.cpp mission_repository.cpp schedule_repository.cpp
  PUBLIC we_runtime we_site
  PRIVATE SQLite::SQLite3 nlohmann_json::nlohmann_json spdlog::spdlog)
