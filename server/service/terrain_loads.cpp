#include "service/terrain_loads.h"

#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <new>
#include <stdexcept>

#include "geo/raster_io.h"
#include "geo/raster_source.h"
#include "service/tile_geometry.h"

namespace terralux::service {

std::size_t usableMemoryBytes() {
  std::size_t bytes = static_cast<std::size_t>(sysconf(_SC_PHYS_PAGES)) *
                      static_cast<std::size_t>(sysconf(_SC_PAGE_SIZE));
  // cgroup v2, then v1: "max" or a figure far above the machine's means no limit.
  for (const char* path : {"/sys/fs/cgroup/memory.max",
                           "/sys/fs/cgroup/memory/memory.limit_in_bytes"}) {
    std::ifstream in(path);
    unsigned long long limit = 0;
    if (in >> limit && limit > 0 && limit < bytes) bytes = static_cast<std::size_t>(limit);
  }
  return bytes;
}

std::unique_ptr<ServedTerrain> loadTerrain(const std::string& name, const std::string& path,
                                           const LoadOptions& options) {
  geo::requireRaster(path);  // /vsicurl/ and the other GDAL virtual paths go to GDAL
  auto raster = std::make_shared<const geo::RasterSource>(path);
  const std::size_t samples = static_cast<std::size_t>(raster->width()) * raster->height();
  const std::size_t bytes = samples * sizeof(float);
  const std::size_t memory = options.memory_bytes ? options.memory_bytes : usableMemoryBytes();
  const std::size_t horizons = footprint(samples, options.terrain.directions);
  const char* why = nullptr;
  char figures[160];
  if (bytes > options.in_memory_bytes) {
    std::snprintf(figures, sizeof figures, "%.0f MiB of heights", bytes / 1048576.0);
    why = figures;
  } else if (horizons > memory / 2) {
    std::snprintf(figures, sizeof figures,
                  "its horizons at %d directions would take %.1f GiB, over half of the %.1f GiB "
                  "of memory", options.terrain.directions, horizons / 1073741824.0,
                  memory / 1073741824.0);
    why = figures;
  }
  if (why) {
    std::fprintf(stderr, "terralux-server: terrain '%s': %s, served windowed; reading its "
                 "coarse levels\n", name.c_str(), why);
    return std::make_unique<ServedTerrain>(name, std::move(raster), options.terrain);
  }
  geo::Terrain t;
  t.description = path;
  t.georef = raster->georef();
  t.field = raster->read(0, 0, raster->width(), raster->height());
  return std::make_unique<ServedTerrain>(name, std::move(t), options.terrain);
}

std::pair<std::string, std::string> TerrainLoads::split(const std::string& spec) {
  const auto eq = spec.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == spec.size())
    throw std::invalid_argument("--terrain needs NAME=PATH, got '" + spec + "'");
  return {spec.substr(0, eq), spec.substr(eq + 1)};
}

TerrainLoads::TerrainLoads(TerrainRegistry& registry, const std::vector<std::string>& specs,
                           LoadOptions options)
    : registry_(registry), options_(std::move(options)) {
  for (const std::string& spec : specs) {
    auto [name, path] = split(spec);
    loads_.push_back({std::move(name), std::move(path), {}});
  }
  std::lock_guard lock(mutex_);
  counts_.pending = static_cast<int>(loads_.size());
  for (const Load& l : loads_) registry_.loading(l.name);
  for (std::size_t i = 0; i < loads_.size(); ++i) loads_[i].thread = std::thread([this, i] { run(i); });
}

TerrainLoads::~TerrainLoads() {
  std::unique_lock lock(mutex_);
  const bool allEnded = counts_.pending == 0;
  lock.unlock();
  for (Load& l : loads_) {
    if (!l.thread.joinable()) continue;
    // A load still running has nowhere to report to but stderr and the registry, which the
    // caller keeps (or leaves by _Exit).
    if (allEnded)
      l.thread.join();
    else
      l.thread.detach();
  }
}

void TerrainLoads::run(std::size_t i) {
  const Load& l = loads_[i];
  std::unique_ptr<ServedTerrain> t;
  std::string error;
  try {
    t = loadTerrain(l.name, l.path, options_);
  } catch (const std::bad_alloc&) {
    error = "not enough memory to load it (serve it windowed: lower --in-memory-mb)";
  } catch (const std::exception& e) {
    error = e.what();  // I/O, a bad raster, an absurd size: this terrain only
  }
  if (t) {
    std::fprintf(stderr, "terralux-server: terrain '%s': %d x %d, %d levels%s%s\n",
                 t->name().c_str(), t->shape(0).width, t->shape(0).height, t->levels(),
                 t->windowed() ? " (windowed), coarse levels " : "",
                 t->windowed() ? describe(t->coarseSource()) : "");
    registry_.add(std::move(t));
  } else {
    std::fprintf(stderr, "terralux-server: error: terrain %s=%s left out: %s\n", l.name.c_str(),
                 l.path.c_str(), error.c_str());
    registry_.failed(l.name);
  }
  std::lock_guard lock(mutex_);
  --counts_.pending;
  if (error.empty()) {
    if (counts_.loaded++ == 0) firstLoaded_ = std::chrono::steady_clock::now();
  } else {
    ++counts_.failed;
  }
  ended_.notify_all();
}

TerrainLoads::Counts TerrainLoads::counts() const {
  std::lock_guard lock(mutex_);
  return counts_;
}

TerrainLoads::Counts TerrainLoads::waitToServe(std::chrono::milliseconds grace) {
  std::unique_lock lock(mutex_);
  for (;;) {
    if (counts_.pending == 0) return counts_;
    if (counts_.loaded > 0) {
      const auto until = firstLoaded_ + grace;
      if (ended_.wait_until(lock, until, [&] { return counts_.pending == 0; })) return counts_;
      break;
    }
    ended_.wait(lock, [&] { return counts_.pending == 0 || counts_.loaded > 0; });
  }
  for (const Load& l : loads_)
    if (registry_.isLoading(l.name))
      std::fprintf(stderr, "terralux-server: terrain '%s' is still loading; serving the others "
                   "meanwhile (it joins when loaded)\n", l.name.c_str());
  return counts_;
}

}  // namespace terralux::service
