#include "service/geometry_cache.h"

#include <chrono>
#include <shared_mutex>
#include <variant>

namespace terralux::service {

TilePlan GeometryCache::plan(const ServedTerrain& terrain, int level, int x, int y,
                            double toleranceDeg) {
  // Pilots are kept per tile, not per tolerance: any number of tolerances costs one pilot
  // per tile, and a tolerance below what a tile can get is clamped (choosePlan), so tiny
  // ones share the plan, and the geometry, at the ladder's top.
  const auto key = std::make_tuple(terrain.name(), level, x, y);
  std::vector<TilePilot> levelPilots;  // in memory: every tile's, row by row
  {
    std::lock_guard lock(pilotsMutex_);
    if (terrain.windowed()) {
      if (auto it = pilots_.find(key); it != pilots_.end())
        return choosePlan(it->second, toleranceDeg);
    } else if (pilots_.count(std::make_tuple(terrain.name(), level, 0, 0))) {
      for (int ty = 0; ty < terrain.tilesY(level); ++ty)
        for (int tx = 0; tx < terrain.tilesX(level); ++tx)
          levelPilots.push_back(pilots_.at(std::make_tuple(terrain.name(), level, tx, ty)));
    }
  }
  // The pilot sees what the tile's geometry will, under the edit lock as compute reads it.
  auto pilotOne = [&](int tx, int ty) {
    ++pilots_run_;
    return pilotTileAt(terrain, level, tx, ty, executor_);
  };
  if (terrain.windowed()) {
    const TilePilot p = pilotOne(x, y);
    std::lock_guard lock(pilotsMutex_);
    pilots_[key] = p;
    return choosePlan(p, toleranceDeg);
  }
  if (levelPilots.empty()) {
    std::shared_lock editLock(terrain.editMutex());
    for (int ty = 0; ty < terrain.tilesY(level); ++ty)
      for (int tx = 0; tx < terrain.tilesX(level); ++tx) levelPilots.push_back(pilotOne(tx, ty));
    // Kept before the edit lock goes: an edit's clear() then comes after, never before, and
    // no pilot of the old heights outlives it.
    std::lock_guard lock(pilotsMutex_);
    for (int ty = 0, i = 0; ty < terrain.tilesY(level); ++ty)
      for (int tx = 0; tx < terrain.tilesX(level); ++tx, ++i)
        pilots_[std::make_tuple(terrain.name(), level, tx, ty)] = levelPilots[i];
  }
  // In memory, one sweep of the whole level serves all its tiles more cheaply than a window
  // per tile (no aprons: a 256-sample tile's window has 3 times its area), so the level
  // takes the count its most demanding tile needs, with exact horizons; flat tiles still
  // skip horizon work.
  const LevelShape& shape = terrain.shape(level);
  const std::size_t texels = std::size_t(shape.width) * shape.height;
  int mostDirections = kPlanDirections.front();
  for (int d : kPlanDirections)
    if (footprint(texels, d) <= entries_.budget() / 2) mostDirections = d;
  int levelDirections = 0;
  for (const TilePilot& p : levelPilots)
    if (!p.flat) levelDirections = std::max(levelDirections, directionsFor(p.e16_deg, toleranceDeg));
  levelDirections = std::min(levelDirections, mostDirections);
  const TilePilot& pilot = levelPilots.at(std::size_t(y) * terrain.tilesX(level) + x);
  TilePlan plan = choosePlan(pilot, toleranceDeg);
  if (plan.horizons) {
    plan.directions = levelDirections;
    plan.far_field = true;
    plan.estimate_deg = estimatedError(pilot.e16_deg, levelDirections);
    // What the level's sweep can give this tile decides whether its tolerance was clamped.
    const double smallest = smallestTolerance(pilot.e16_deg, mostDirections);
    plan.clamped_deg = toleranceDeg < smallest ? smallest : 0;
  }
  return plan;
}

GeometryCache::Key GeometryCache::keyFor(const ServedTerrain& terrain, int level, int x, int y,
                                         const HorizonWork& work, Window& region) {
  Key key{terrain.name(), level, std::nullopt, work};
  // The far field can only be left out of a windowed tile's own geometry.
  if (auto* p = std::get_if<PlannedDirections>(&key.work); p && !terrain.windowed())
    p->far_field = true;
  region = {0, 0, terrain.shape(level).width, terrain.shape(level).height};
  // Per tile: windowed terrains, and flat tiles; in memory, a count of directions is a
  // whole-level geometry of its own.
  if (terrain.windowed() || std::holds_alternative<FlatTile>(work)) {
    key.tile = std::make_pair(x, y);
    region = geometryRegion(terrain, level, terrain.tileWindow(level, x, y));
  }
  return key;
}

std::shared_ptr<const std::vector<float>> GeometryCache::sunHorizon(
    const ServedTerrain& terrain, int level, int x, int y, const HorizonWork& work,
    std::uint64_t version, double gridAzimuth) {
  if (std::holds_alternative<FlatTile>(work)) return nullptr;
  Window region;
  const SunKey key{keyFor(terrain, level, x, y, work, region), version, gridAzimuth};
  auto claim = sunPlanes_.claim(key);
  if (!claim.promise) return claim.future.get();  // waits, unlocked
  try {
    // In memory the heights are read under the edit lock, and only while they are still the
    // version the geometry was made from (else the tile stays interpolated).
    std::shared_lock editLock(terrain.editMutex(), std::defer_lock);
    if (!terrain.windowed()) editLock.lock();
    std::shared_ptr<const std::vector<float>> plane;
    if (terrain.windowed() || terrain.version() == version)
      plane = std::make_shared<const std::vector<float>>(
          horizonAlong(terrain, level, key.geometry.tile, key.geometry.work, region,
                       gridAzimuth, *method_, executor_));
    claim.promise->set_value(plane);
    sunPlanes_.publish(key, claim.ticket, plane ? plane->size() * sizeof(float) : 0);
    return plane;
  } catch (...) {
    claim.promise->set_exception(std::current_exception());
    sunPlanes_.abandon(key, claim.ticket);
    throw;
  }
}

GeometryCache::Result GeometryCache::get(const ServedTerrain& terrain, int level, int x, int y,
                                         const HorizonWork& work) {
  Window region;
  const Key key = keyFor(terrain, level, x, y, work, region);
  auto claim = entries_.claim(key);
  if (!claim.promise) {
    const Versioned v = claim.future.get();  // waits, unlocked
    return {v.geometry, region.x0, region.y0, true, 0, v.version};
  }
  // This request computes; others asking meanwhile wait on the future.
  const auto t0 = std::chrono::steady_clock::now();
  try {
    // An in-memory terrain's levels may be edited: the heights and the version are read, and
    // the result published, under the edit lock, so that an edit either comes before all of
    // it (and this computes the edited terrain) or after (and finds it cached, to update).
    std::shared_lock editLock(terrain.editMutex(), std::defer_lock);
    if (!terrain.windowed()) editLock.lock();
    const std::uint64_t version = terrain.version();
    const ComputedGeometry made =
        computeGeometry(terrain, level, key.tile, key.work, region, *method_, executor_, shared_);
    if (made.from_disk) ++diskHits_;
    claim.promise->set_value({made.geometry, version});
    entries_.publish(key, claim.ticket, footprint(*made.geometry));
    return {made.geometry, region.x0, region.y0, false,
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(),
            version};
  } catch (...) {
    claim.promise->set_exception(std::current_exception());
    entries_.abandon(key, claim.ticket);
    throw;
  }
}

int GeometryCache::clear(const std::string& terrain, bool tilesOnly) {
  {
    std::lock_guard lock(pilotsMutex_);
    for (auto it = pilots_.begin(); it != pilots_.end();)
      it = terrain.empty() || std::get<0>(it->first) == terrain ? pilots_.erase(it)
                                                                : std::next(it);
  }
  // tilesOnly drops entries still being computed too: one may have read the old heights just
  // before the edit (its requester still gets it; the cache keeps no stale copy).
  sunPlanes_.dropIf([&](const SunKey& key, bool) {
    return terrain.empty() || key.geometry.terrain == terrain;
  });
  return entries_.dropIf([&](const Key& key, bool made) {
    return (terrain.empty() || key.terrain == terrain) &&
           (tilesOnly ? !std::holds_alternative<TerrainDirections>(key.work) : made);
  });
}

int GeometryCache::dropTerrain(const std::string& terrain) {
  {
    std::lock_guard lock(pilotsMutex_);
    for (auto it = pilots_.begin(); it != pilots_.end();)
      it = std::get<0>(it->first) == terrain ? pilots_.erase(it) : std::next(it);
  }
  sunPlanes_.dropIf([&](const SunKey& key, bool) { return key.geometry.terrain == terrain; });
  return entries_.dropIf([&](const Key& key, bool) { return key.terrain == terrain; });
}

std::shared_ptr<const LightingGeometry> GeometryCache::cachedLevel(const std::string& terrain,
                                                                   int level) {
  const auto v = entries_.ready(Key{terrain, level, std::nullopt, TerrainDirections{}});
  return v ? v->geometry : nullptr;
}

void GeometryCache::replaceLevel(const std::string& terrain, int level,
                                 std::shared_ptr<const LightingGeometry> geometry,
                                 std::uint64_t version) {
  const std::size_t size = footprint(*geometry);
  entries_.put(Key{terrain, level, std::nullopt, TerrainDirections{}},
               {std::move(geometry), version}, size);
}

std::size_t GeometryCache::bytes() const { return entries_.bytes(); }

int GeometryCache::computations() const { return entries_.claims(); }

}  // namespace terralux::service
