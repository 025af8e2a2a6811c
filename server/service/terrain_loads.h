// The server's terrains loaded in parallel, each in isolation: one that fails is left out
// with a line saying why, and one that hangs (an object store that stops answering) holds up
// only itself: serving starts without it, and it joins the registry if it ever loads.
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "service/terrain_registry.h"

namespace terralux::service {

// Where a terrain is served from: a raster with more heights than `inMemoryBytes`, or whose
// whole-level horizons would take more than half of `memoryBytes` (the machine's, or its
// container's), is served windowed (a tile at a time); others are held in memory.
struct LoadOptions {
  TerrainOptions terrain;
  std::size_t in_memory_bytes = std::size_t{512} << 20;
  std::size_t memory_bytes = 0;  // 0: usableMemoryBytes()
};

// Physical memory, or the cgroup's limit where that is lower (a container's).
std::size_t usableMemoryBytes();

// One NAME=PATH; throws what the load throws (geo::RasterError and the like).
std::unique_ptr<ServedTerrain> loadTerrain(const std::string& name, const std::string& path,
                                           const LoadOptions& options);

class TerrainLoads {
 public:
  // NAME=PATH split, or std::invalid_argument naming the spec; check() does so for every
  // spec and refuses a name given twice: call it before any load starts.
  static std::pair<std::string, std::string> split(const std::string& spec);
  static void check(const std::vector<std::string>& specs);

  // Starts a thread per spec; each adds its terrain to `registry` when loaded (until then
  // the registry says it is loading). The threads share the registry and the loads' state,
  // so that one still running (a hung store) outlives this object safely.
  TerrainLoads(std::shared_ptr<TerrainRegistry> registry, const std::vector<std::string>& specs,
               LoadOptions options);
  // Joins the loads that have ended; ones still running are detached.
  ~TerrainLoads();
  TerrainLoads(const TerrainLoads&) = delete;
  TerrainLoads& operator=(const TerrainLoads&) = delete;

  struct Counts {
    int loaded = 0, failed = 0, pending = 0;
  };
  // Waits until every load has ended, or until `grace` after the first success with others
  // still running (those are named on stderr).
  Counts waitToServe(std::chrono::milliseconds grace);
  Counts counts() const;

 private:
  struct State;
  static void run(const std::shared_ptr<State>& state, std::size_t i);
  std::shared_ptr<State> state_;
  std::vector<std::thread> threads_;
};

}  // namespace terralux::service
