// Lighting geometry for tiles, computed once and kept within a byte budget: the policy of
// what is cached under which key (whole levels in memory, tiles when windowed or adaptive)
// and how edits bring it up to date. What a geometry holds is tile_geometry's business, how
// entries are kept byte_budget_cache's.
#pragma once

#include <atomic>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <tuple>
#include <utility>

#include "engine/adaptive.h"
#include "engine/executor.h"
#include "engine/horizon.h"
#include "engine/lighting_geometry.h"
#include "service/byte_budget_cache.h"
#include "service/disk_cache.h"
#include "service/served_terrain.h"
#include "service/shared_horizons.h"
#include "service/tile_geometry.h"
#include "service/work_leases.h"

namespace terralux::service {

// Lighting geometry (horizons, normals, sky indices) for tiles, computed once even when many
// requests ask at the same time, and kept within a byte budget (least recently used first
// out). In-memory terrains get one geometry per level (exact whole-level horizons); windowed
// terrains one per tile: the tile and a margin, from a near window plus the far field.
class GeometryCache {
 public:
  // disk, when given, keeps horizons across restarts (and replicas sharing its folder);
  // leases, when given, let replicas sharing it compute each cold entry once (none: a
  // single server's LocalLeases). Horizons come from the engine's method of that name
  // (makeHorizonMethod; InvalidInput for an unknown one); the name is part of every disk key.
  GeometryCache(std::size_t budgetBytes, Executor& executor, DiskCache* disk = nullptr,
                std::string_view horizonMethod = "sweep", WorkLeases* leases = nullptr)
      : entries_(budgetBytes), sunPlanes_(budgetBytes / 16), executor_(executor),
        shared_(disk, leases),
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
  // The horizon along a grid azimuth (radians: the sun's) over the texels of get()'s geometry
  // for the same tile and work, from the terrain at `version` (that geometry's): horizonAlong
  // in tile_geometry.h. Made once per geometry, version and azimuth, and kept within a
  // sixteenth of the budget, so the tiles of an in-memory level at one sun position share
  // one sweep of the level. Null for a flat tile, and where an in-memory level was edited
  // since `version`.
  std::shared_ptr<const std::vector<float>> sunHorizon(const ServedTerrain& terrain, int level,
                                                       int x, int y, const HorizonWork& work,
                                                       std::uint64_t version,
                                                       double gridAzimuth);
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
  // Horizons computed, and read from the disk cache, by this process (SharedHorizons).
  SharedHorizons::Counts horizonCounts() const { return shared_.counts(); }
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
  static int tileMargin() { return service::tileMargin(); }

 private:
  struct Key {
    std::string terrain;
    int level;
    std::optional<std::pair<int, int>> tile;  // (x, y); none: the whole level
    HorizonWork work;                         // as in get()
    auto operator<=>(const Key&) const = default;
  };
  // get()'s key for a tile and work, and the region its geometry covers.
  static Key keyFor(const ServedTerrain& terrain, int level, int x, int y,
                    const HorizonWork& work, Window& region);
  struct SunKey {
    Key geometry;
    std::uint64_t version;
    double azimuth;
    auto operator<=>(const SunKey&) const = default;
  };
  // A geometry and the terrain version it was computed from, published together.
  struct Versioned {
    std::shared_ptr<const LightingGeometry> geometry;
    std::uint64_t version = 0;
  };
  ByteBudgetCache<Key, Versioned> entries_;
  ByteBudgetCache<SunKey, std::shared_ptr<const std::vector<float>>> sunPlanes_;
  Executor& executor_;
  SharedHorizons shared_;
  std::unique_ptr<const HorizonMethod> method_;
  std::atomic<int> diskHits_{0}, pilots_run_{0};
  mutable std::mutex pilotsMutex_;
  // The pilot of each tile planned (terrain, level, x, y); guarded by pilotsMutex_
  std::map<std::tuple<std::string, int, int, int>, TilePilot> pilots_;
};

}  // namespace terralux::service
