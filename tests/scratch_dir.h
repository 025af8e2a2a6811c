// A folder for one test process's files, removed when the process ends (ctest runs each
// test in its own process, so tests never see each other's files).
#pragma once

#include <unistd.h>

#include <filesystem>
#include <string>
#include <system_error>

namespace terralux::test {

inline const std::filesystem::path& scratchDir(const std::string& prefix) {
  struct Dir {
    std::filesystem::path path;
    ~Dir() {
      std::error_code ec;
      std::filesystem::remove_all(path, ec);
    }
  };
  static const Dir dir{[&] {
    auto p = std::filesystem::temp_directory_path() / (prefix + std::to_string(getpid()));
    std::filesystem::create_directories(p);
    return p;
  }()};
  return dir.path;
}

}  // namespace terralux::test
