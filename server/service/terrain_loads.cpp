#include "service/terrain_loads.h"

#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <new>
#include <set>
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

void TerrainLoads::check(const std::vector<std::string>& specs) {
  std::set<std::string> names;
  for (const std::string& spec : specs)
    if (!names.insert(split(spec).first).second)
      throw std::invalid_argument("--terrain: the name '" + split(spec).first + "' is given twice");
}

struct TerrainLoads::State {
  std::shared_ptr<TerrainRegistry> registry;
  LoadOptions options;
  struct Load {
    std::string name, path;
  };
  std::vector<Load> loads;
  std::mutex mutex;
  std::condition_variable ended;
  Counts counts;                                        // guarded by mutex
  std::chrono::steady_clock::time_point firstLoaded{};  // guarded by mutex
};

TerrainLoads::TerrainLoads(std::shared_ptr<TerrainRegistry> registry,
                           const std::vector<std::string>& specs, LoadOptions options)
    : state_(std::make_shared<State>()) {
  check(specs);
  state_->registry = std::move(registry);
  state_->options = std::move(options);
  for (const std::string& spec : specs) {
    auto [name, path] = split(spec);
    state_->registry->loading(name);
    state_->loads.push_back({std::move(name), std::move(path)});
  }
  state_->counts.pending = static_cast<int>(state_->loads.size());
  for (std::size_t i = 0; i < state_->loads.size(); ++i)
    threads_.emplace_back([state = state_, i] { run(state, i); });
}

TerrainLoads::~TerrainLoads() {
  const bool allEnded = counts().pending == 0;
  for (std::thread& t : threads_) {
    if (allEnded)
      t.join();
    else
      t.detach();  // it holds the state and the registry itself
  }
}

void TerrainLoads::run(const std::shared_ptr<State>& state, std::size_t i) {
  const State::Load& l = state->loads[i];
  std::unique_ptr<ServedTerrain> t;
  std::string error;
  try {
    t = loadTerrain(l.name, l.path, state->options);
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
    try {
      state->registry->add(std::move(t));
    } catch (const std::invalid_argument& e) {
      error = e.what();
    }
  }
  if (!error.empty()) {
    std::fprintf(stderr, "terralux-server: error: terrain %s=%s left out: %s\n", l.name.c_str(),
                 l.path.c_str(), error.c_str());
    state->registry->failed(l.name);
  }
  std::lock_guard lock(state->mutex);
  --state->counts.pending;
  if (error.empty()) {
    if (state->counts.loaded++ == 0) state->firstLoaded = std::chrono::steady_clock::now();
  } else {
    ++state->counts.failed;
  }
  state->ended.notify_all();
}

TerrainLoads::Counts TerrainLoads::counts() const {
  std::lock_guard lock(state_->mutex);
  return state_->counts;
}

TerrainLoads::Counts TerrainLoads::waitToServe(std::chrono::milliseconds grace) {
  State& st = *state_;
  std::unique_lock lock(st.mutex);
  for (;;) {
    if (st.counts.pending == 0) return st.counts;
    if (st.counts.loaded > 0) {
      const auto until = st.firstLoaded + grace;
      if (st.ended.wait_until(lock, until, [&] { return st.counts.pending == 0; })) return st.counts;
      break;
    }
    st.ended.wait(lock, [&] { return st.counts.pending == 0 || st.counts.loaded > 0; });
  }
  for (const State::Load& l : st.loads)
    if (st.registry->isLoading(l.name))
      std::fprintf(stderr, "terralux-server: terrain '%s' is still loading; serving the others "
                   "meanwhile (it joins when loaded)\n", l.name.c_str());
  return st.counts;
}

}  // namespace terralux::service
