#pragma once

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>

namespace we::test {

/// The repository root (ctest sets WETEXPLORER_SOURCE_DIR; the working
/// directory is the root too).
inline std::filesystem::path source_dir() {
  if (const char* d = std::getenv("WETEXPLORER_SOURCE_DIR")) return d;
  return std::filesystem::current_path();
}

/// The shared instrument data ($WETEXPLORER_DATA, else ../shared/data beside
/// the repository). Empty when absent: tests skip with a message.
inline std::filesystem::path data_dir() {
  if (const char* d = std::getenv("WETEXPLORER_DATA")) return d;
  const auto p = source_dir().parent_path() / "shared" / "data";
  std::error_code ec;
  return std::filesystem::is_directory(p, ec) ? p : std::filesystem::path();
}

/// A fresh folder under the system temp dir, removed on destruction.
class TempDir {
 public:
  TempDir() {
    std::random_device rd;
    path_ = std::filesystem::temp_directory_path() /
            ("we_test_" + std::to_string(rd()) + std::to_string(rd()));
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path write(const std::string& name, const std::string& text) const {
    const auto p = path_ / name;
    std::filesystem::create_directories(p.parent_path());
    std::ofstream(p) << text;
    return p;
  }

 private:
  std::filesystem::path path_;
};

}  // namespace we::test
