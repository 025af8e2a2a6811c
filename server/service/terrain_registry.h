// The terrains a server serves: their pyramid levels, tiling, and the cached lighting
// geometry (horizons, normals, sky indices) of each level.
#pragma once

#include <atomic>
#include <future>
#include <limits>
#include <list>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <shared_mutex>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "engine/adaptive.h"
#include "engine/executor.h"
#include "engine/far_field.h"
#include "engine/horizon.h"
#include "engine/lighting_geometry.h"
#include "engine/terrain_edit.h"
#include "engine/terrain_generator.h"
#include "geo/raster_io.h"
#include "geo/raster_source.h"
#include "service/coarse_levels.h"
#include "service/disk_cache.h"
#include "service/writer_first_mutex.h"

namespace terralux::service {

struct TerrainOptions {
  int tile_size = 256;  // texels per tile side
  int directions = 16;  // horizon directions
  // Windowed terrains: samples of terrain read around a tile for its near-field horizons;
  // beyond them the far field takes over.
  int apron = 80;
  // Windowed terrains: the coarse levels kept in memory (for the far field and for coarse
  // tiles) start at the first level whose heights fit in this many bytes.
  std::size_t coarse_bytes = std::size_t{128} << 20;
  // Windowed terrains: rasters of at most this many cells build those levels from every
  // base sample before serving (equal to halving the whole raster); larger ones from their
  // overviews, or one base sample in 2^L, and serve within seconds (coarse_levels.h).
  std::int64_t whole_read_cells = std::numeric_limits<std::int64_t>::max();
};

// A tile of a level.
struct TileRef {
  int level, x, y;
  auto operator<=>(const TileRef&) const = default;
};

// What horizons a geometry is computed with: the terrain's own directions; a count a tile's
// plan chose (adaptive quality), with or without the far field; or none, for a flat tile
// that nothing rises above (each texel's horizon its own tangent plane).
struct TerrainDirections {
  auto operator<=>(const TerrainDirections&) const = default;
};
struct PlannedDirections {
  int count = 16;
  bool far_field = true;  // false (windowed terrains): the near window alone
  auto operator<=>(const PlannedDirections&) const = default;
};
struct FlatTile {
  auto operator<=>(const FlatTile&) const = default;
};
using HorizonWork = std::variant<TerrainDirections, PlannedDirections, FlatTile>;

// The size of a level: level l + 1 has (n + 1) / 2 samples per side of level l's n, and
// twice its cell size.
struct LevelShape {
  int width = 0, height = 0;
  double dx = 1, dy = 1;
};

// A terrain as served: its pyramid levels and tiling. Either held in memory whole (every
// level, exact whole-level horizons), or windowed: read from its raster a window at a time,
// with only the coarse levels in memory, so that terrains larger than memory can be served.
class ServedTerrain {
 public:
  // In memory: every level is held.
  ServedTerrain(std::string name, geo::Terrain terrain, const TerrainOptions& options);
  // Windowed: levels finer than the first one that fits options.coarse_bytes are read from
  // `raster` on demand. Reads the coarse levels as readCoarseLevel does.
  ServedTerrain(std::string name, std::shared_ptr<const geo::RasterSource> raster,
                const TerrainOptions& options);

  const std::string& name() const { return name_; }
  const geo::Georeference& georef() const { return georef_; }
  const std::string& description() const { return description_; }
  bool windowed() const { return raster_ != nullptr; }
  const TerrainOptions& options() const { return options_; }
  int tileSize() const { return options_.tile_size; }
  int directions() const { return options_.directions; }
  int levels() const { return static_cast<int>(shapes_.size()); }
  const LevelShape& shape(int level) const { return shapes_[level]; }
  // The first level held in memory (0 for in-memory terrains).
  int firstHeldLevel() const { return firstHeld_; }
  // A held level (level >= firstHeldLevel()).
  const Heightfield& heldLevel(int level) const { return held_[level - firstHeld_]; }
  // Heights of a window of a level (inside it), read from the raster when not held. Voids
  // are flagged and filled as in Heightfield.
  // `version`, when given, is set to the version the heights are of.
  Heightfield heights(int level, const Window& w, std::uint64_t* version = nullptr) const;
  // The held levels as a height pyramid for the far field (factors relative to level 0).
  const std::vector<HeightLevel>& farField() const { return farField_; }

  int tilesX(int level) const;
  int tilesY(int level) const;
  // The tile's samples: tile_size + 1 per side, fewer at the east and south edges.
  Window tileWindow(int level, int x, int y) const;
  // 1 as loaded, one more for every edit.
  std::uint64_t version() const { return version_.load(); }
  // A hash chained over the edits applied, 0 for none.
  std::uint64_t editDigest() const { return digest_.load(); }
  double minHeight() const { return minHeight_.load(); }
  double maxHeight() const { return maxHeight_.load(); }

  // Edits change held levels in place: readers of a held level of an in-memory terrain hold
  // this shared (heights() does so itself), applyEdit needs it exclusively.
  WriterFirstMutex& editMutex() const { return editMutex_; }
  // In-memory terrains: applies `edit` to level 0, rebuilds the coarser levels from it and
  // bumps the version. Returns the changed samples of every level (empty where none changed).
  // The caller holds editMutex() exclusively. Throws InvalidInput for a bad edit or a
  // windowed terrain (read-only: it is served from its raster).
  std::vector<SampleRect> applyEdit(const HeightEdit& edit);
  // A hash of the held levels as loaded (heights, voids, cell sizes): windowed tiles read
  // their far field from these, so it is part of their cache keys. 0 for in-memory terrains,
  // whose keys hash the whole level they are computed from.
  std::uint64_t heldLevelsDigest() const { return heldDigest_; }
  // Meridian convergence at the centre (degrees): grid azimuth = true azimuth - this.
  double convergenceDeg() const { return convergenceDeg_; }
  // Windowed terrains: where the held levels came from.
  CoarseSource coarseSource() const { return coarseSource_; }

 private:
  void finish();  // shapes of the held levels, far field, height range, convergence
  void measureHeights();  // min and max over the finest held level
  std::string name_, description_;
  geo::Georeference georef_;
  TerrainOptions options_;
  std::shared_ptr<const geo::RasterSource> raster_;  // null: in memory
  std::vector<LevelShape> shapes_;
  int firstHeld_ = 0;
  std::vector<Heightfield> held_;  // levels firstHeld_, firstHeld_ + 1, ...
  std::vector<HeightLevel> farField_;
  std::atomic<double> minHeight_{0}, maxHeight_{0};
  double convergenceDeg_ = 0;
  std::uint64_t heldDigest_ = 0;
  CoarseSource coarseSource_ = CoarseSource::kHalved;
  std::atomic<std::uint64_t> version_{1}, digest_{0};
  mutable WriterFirstMutex editMutex_;
};

// Lighting geometry (horizons, normals, sky indices) for tiles, computed once even when many
// requests ask at the same time, and kept within a byte budget (least recently used first
// out). In-memory terrains get one geometry per level (exact whole-level horizons); windowed
// terrains one per tile: the tile and a margin, from a near window plus the far field.
class GeometryCache {
 public:
  // disk, when given, keeps horizons across restarts (and replicas sharing its folder).
  // Horizons come from the engine's method of that name (makeHorizonMethod; InvalidInput
  // for an unknown one); the name is part of every disk key.
  GeometryCache(std::size_t budgetBytes, Executor& executor, DiskCache* disk = nullptr,
                std::string_view horizonMethod = "sweep")
      : budget_(budgetBytes), executor_(executor), disk_(disk),
        method_(makeHorizonMethod(horizonMethod)) {}

  struct Result {
    std::shared_ptr<const LightingGeometry> geometry;
    int x0 = 0, y0 = 0;  // level sample of the geometry's (0, 0)
    bool hit = false;
    double seconds = 0;  // time spent computing, 0 on a hit
    std::uint64_t version = 0;  // the terrain version it was computed from
  };
  // The geometry that covers tile (x, y) of a level, and a margin around it where it has one.
  // PlannedDirections: that many horizon directions, for an in-memory terrain as a
  // whole-level geometry, for a windowed one the tile's own from a near window and (unless
  // the plan leaves it out) the far field; FlatTile: the tile without horizon work.
  Result get(const ServedTerrain& terrain, int level, int x, int y,
             const HorizonWork& work = TerrainDirections{});
  // The plan of a tile for a horizon tolerance (degrees), from the tile's pilot, made once
  // and kept whatever the tolerance; one below what the tile can get is clamped to the
  // smallest it can (TilePlan::clamped_deg). In memory, every tile of the level is piloted
  // at once and all that need horizons get the count the most demanding one needs (they
  // share one whole-level sweep), at most the count whose level geometry fits in half the
  // budget: more would be evicted by the level's fixed geometry and computed again on every
  // alternation (a tolerance it cannot meet is clamped as above).
  TilePlan plan(const ServedTerrain& terrain, int level, int x, int y, double toleranceDeg);
  std::size_t bytes() const;
  int computations() const;  // entries built (from disk or from scratch)
  int pilots() const { return pilots_run_.load(); }  // tile pilots run by plan()
  // Drops the finished entries of a terrain (all terrains when empty); returns how many.
  // tilesOnly: only the per-tile geometry of in-memory terrains (adaptive quality), and the
  // plans, which an edit makes stale.
  int clear(const std::string& terrain, bool tilesOnly = false);
  int diskHits() const { return diskHits_.load(); }
  // In-memory terrains: a level's finished geometry if it is cached (null if not), and the
  // replacement of it by one brought up to date for `version` after an edit.
  std::shared_ptr<const LightingGeometry> cachedLevel(const std::string& terrain, int level);
  void replaceLevel(const std::string& terrain, int level,
                    std::shared_ptr<const LightingGeometry> geometry, std::uint64_t version);
  Executor& executor() { return executor_; }
  const HorizonMethod& method() const { return *method_; }
  // Drops every entry of a terrain, those being computed too (their requesters still get
  // them): for an edit that cannot bring the cached levels up to date. Returns how many.
  int dropTerrain(const std::string& terrain);

  // Texels of margin kept around a per-tile geometry: what lighting the tile reads past it
  // (relightApron) for the lighting requests get. Requests cannot set the interreflection
  // radius (lightingFromRequest keeps the engine's), so that is the engine's default's.
  static int tileMargin();

 private:
  struct Key {
    std::string terrain;
    int level;
    std::optional<std::pair<int, int>> tile;  // (x, y); none: the whole level
    HorizonWork work;                         // as in get()
    auto operator<=>(const Key&) const = default;
  };
  // A geometry and the terrain version it was computed from, published together.
  struct Versioned {
    std::shared_ptr<const LightingGeometry> geometry;
    std::uint64_t version = 0;
  };
  struct Entry {
    std::shared_future<Versioned> future;
    int x0 = 0, y0 = 0;
    std::size_t bytes = 0;
    std::list<Key>::iterator lru;
  };
  std::shared_ptr<const LightingGeometry> compute(const ServedTerrain& terrain, const Key& key,
                                                  const Window& region);
  void evict();  // requires mutex_
  std::size_t budget_;
  Executor& executor_;
  DiskCache* disk_;
  std::unique_ptr<const HorizonMethod> method_;
  std::atomic<int> diskHits_{0}, pilots_run_{0};
  mutable std::mutex mutex_;
  std::map<Key, Entry> entries_;  // guarded by mutex_
  // The pilot of each tile planned (terrain, level, x, y); guarded by mutex_
  std::map<std::tuple<std::string, int, int, int>, TilePilot> pilots_;
  std::list<Key> lru_;            // front = most recent; guarded by mutex_
  std::size_t bytes_ = 0;         // guarded by mutex_
  int computations_ = 0;          // guarded by mutex_
};

class TerrainRegistry {
 public:
  void add(std::unique_ptr<ServedTerrain> terrain);
  const ServedTerrain* find(const std::string& name) const;
  ServedTerrain* find(const std::string& name);
  std::vector<const ServedTerrain*> all() const;

 private:
  std::map<std::string, std::unique_ptr<ServedTerrain>> terrains_;
};

// The embedded procedural terrain as a served terrain named `name` (a local grid in metres).
std::unique_ptr<ServedTerrain> makeDemoTerrain(const std::string& name, const TerrainSpec& spec,
                                               const TerrainOptions& options);

// The horizon options a terrain's geometry is computed with.
HorizonOptions horizonOptionsFor(const ServedTerrain& terrain);

// Bytes held by a lighting geometry (for the cache budget), and by one of `texels` texels
// and `directions` directions.
std::size_t footprint(const LightingGeometry& g);
std::size_t footprint(std::size_t texels, int directions);

}  // namespace terralux::service
