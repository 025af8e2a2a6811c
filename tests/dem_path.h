// The shared real DEMs (../shared/data/dem beside the project) and what a test or benchmark
// does when one is missing: CI always has them, so there (the environment variable CI set, as
// CI runs) a missing DEM fails, naming it; elsewhere (a machine without the shared data) the
// test is skipped, saying which DEM.
#pragma once

#include <cstdlib>
#include <filesystem>
#include <string>

namespace terralux::test {

// CI set to anything but "", "0" or "false".
inline bool inCi() {
  const char* ci = std::getenv("CI");
  return ci && *ci && std::string(ci) != "0" && std::string(ci) != "false";
}

// The DEM folder: $TERRALUX_DEM_DIR when set, else `builtIn` (CMake's TERRALUX_DEM_DIR).
inline std::filesystem::path demDir(const char* builtIn) {
  const char* env = std::getenv("TERRALUX_DEM_DIR");
  return env && *env ? env : builtIn;
}

// What to say of a missing DEM: skipped outside CI, an error in CI.
inline std::string demMissing(const std::filesystem::path& path) {
  return "DEM " + path.string() + " missing" +
         (inCi() ? " (CI is set, and CI always has the shared DEMs)" : " (skipped outside CI)");
}

#if defined(GOOGLETEST_INCLUDE_GTEST_GTEST_H_) && defined(TERRALUX_DEM_DIR)
// The shared DEM `name`; when it is missing, skips the test (outside CI) or fails it (in CI),
// naming the path, and returns an empty path: `if (path.empty()) return;`.
inline std::filesystem::path requireDem(const std::string& name) {
  const std::filesystem::path path = demDir(TERRALUX_DEM_DIR) / name;
  if (std::filesystem::exists(path)) return path;
  if (inCi())
    ADD_FAILURE() << demMissing(path);
  else
    [&] { GTEST_SKIP() << demMissing(path); }();
  return {};
}
#endif

}  // namespace terralux::test
