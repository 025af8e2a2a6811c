// The terrains a server serves: their pyramid levels, tiling, and the cached lighting
// geometry (horizons, normals, sky indices) of each level.
#pragma once

#include <atomic>
#include <future>
#include <list>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "engine/executor.h"
#include "engine/lighting_geometry.h"
#include "engine/terrain_generator.h"
#include "geo/raster_io.h"
#include "service/disk_cache.h"

namespace terralux::service {

struct TerrainOptions {
  int tile_size = 256;  // texels per tile side
  int directions = 16;  // horizon directions
};

// Samples [x0, x0 + w) x [y0, y0 + h) of a level.
struct Window {
  int x0, y0, w, h;
};

class ServedTerrain {
 public:
  ServedTerrain(std::string name, geo::Terrain terrain, const TerrainOptions& options);

  const std::string& name() const { return name_; }
  const geo::Terrain& source() const { return source_; }
  int tileSize() const { return options_.tile_size; }
  int directions() const { return options_.directions; }
  int levels() const { return static_cast<int>(levels_.size()); }
  const Heightfield& level(int l) const { return levels_[l]; }
  int tilesX(int level) const;
  int tilesY(int level) const;
  // The tile's samples: tile_size + 1 per side, fewer at the east and south edges.
  Window tileWindow(int level, int x, int y) const;
  std::uint64_t version() const { return 1; }
  double minHeight() const { return minHeight_; }
  double maxHeight() const { return maxHeight_; }
  // Meridian convergence at the centre (degrees): grid azimuth = true azimuth - this.
  double convergenceDeg() const { return convergenceDeg_; }

 private:
  std::string name_;
  geo::Terrain source_;
  TerrainOptions options_;
  std::vector<Heightfield> levels_;  // level 0 is source_.field
  double minHeight_ = 0, maxHeight_ = 0, convergenceDeg_ = 0;
};

// Whole-level lighting geometry, computed once per (terrain, level) even when many requests
// ask at the same time, and kept within a byte budget (least recently used first out).
class GeometryCache {
 public:
  // disk, when given, keeps horizons across restarts (and replicas sharing its folder).
  GeometryCache(std::size_t budgetBytes, Executor& executor, DiskCache* disk = nullptr)
      : budget_(budgetBytes), executor_(executor), disk_(disk) {}

  struct Result {
    std::shared_ptr<const LightingGeometry> geometry;
    bool hit = false;
    double seconds = 0;  // time spent computing, 0 on a hit
  };
  Result get(const ServedTerrain& terrain, int level);
  std::size_t bytes() const;
  int computations() const;  // levels whose geometry was built (from disk or from scratch)
  int diskHits() const { return diskHits_.load(); }

 private:
  using Key = std::pair<std::string, int>;
  struct Entry {
    std::shared_future<std::shared_ptr<const LightingGeometry>> future;
    std::size_t bytes = 0;
    std::list<Key>::iterator lru;
  };
  void evict();  // requires mutex_
  std::size_t budget_;
  Executor& executor_;
  DiskCache* disk_;
  std::atomic<int> diskHits_{0};
  mutable std::mutex mutex_;
  std::map<Key, Entry> entries_;  // guarded by mutex_
  std::list<Key> lru_;            // front = most recent; guarded by mutex_
  std::size_t bytes_ = 0;         // guarded by mutex_
  int computations_ = 0;          // guarded by mutex_
};

class TerrainRegistry {
 public:
  void add(std::unique_ptr<ServedTerrain> terrain);
  const ServedTerrain* find(const std::string& name) const;
  std::vector<const ServedTerrain*> all() const;

 private:
  std::map<std::string, std::unique_ptr<ServedTerrain>> terrains_;
};

// The embedded procedural terrain as a served terrain named `name` (a local grid in metres).
std::unique_ptr<ServedTerrain> makeDemoTerrain(const std::string& name, const TerrainSpec& spec,
                                               const TerrainOptions& options);

// Bytes held by a lighting geometry (for the cache budget).
std::size_t footprint(const LightingGeometry& g);

}  // namespace terralux::service
