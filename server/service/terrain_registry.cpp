#include "service/terrain_registry.h"

#include <chrono>
#include <cmath>
#include <optional>

#include "engine/far_field.h"
#include "engine/horizon.h"

namespace terralux::service {


ServedTerrain::ServedTerrain(std::string name, geo::Terrain terrain, const TerrainOptions& options)
    : name_(std::move(name)), source_(std::move(terrain)), options_(options) {
  levels_.push_back(source_.field);
  while (std::max(levels_.back().width(), levels_.back().height()) > options_.tile_size + 1)
    levels_.push_back(halveResolution(levels_.back()));
  const Heightfield& f = levels_.front();
  convergenceDeg_ = geo::meridianConvergenceDeg(source_.georef, f.width(), f.height());
  minHeight_ = INFINITY;
  maxHeight_ = -INFINITY;
  for (std::size_t i = 0; i < f.size(); ++i) {
    if (f.voidMask()[i]) continue;
    minHeight_ = std::min<double>(minHeight_, f.heights()[i]);
    maxHeight_ = std::max<double>(maxHeight_, f.heights()[i]);
  }
}

int ServedTerrain::tilesX(int level) const {
  return std::max(1, (levels_[level].width() - 1 + options_.tile_size - 1) / options_.tile_size);
}

int ServedTerrain::tilesY(int level) const {
  return std::max(1,
                  (levels_[level].height() - 1 + options_.tile_size - 1) / options_.tile_size);
}

Window ServedTerrain::tileWindow(int level, int x, int y) const {
  const Heightfield& f = levels_[level];
  const int t = options_.tile_size;
  const int x0 = x * t, y0 = y * t;
  return {x0, y0, std::min(t + 1, f.width() - x0), std::min(t + 1, f.height() - y0)};
}

std::unique_ptr<ServedTerrain> makeDemoTerrain(const std::string& name, const TerrainSpec& spec,
                                               const TerrainOptions& options) {
  geo::Terrain t;
  t.field = generateTerrain(spec);
  t.georef.geotransform = {0, spec.cell_size, 0, 0, 0, -spec.cell_size};
  t.description = "embedded demo terrain, seed " + std::to_string(spec.seed);
  return std::make_unique<ServedTerrain>(name, std::move(t), options);
}

std::size_t footprint(const LightingGeometry& g) {
  const std::size_t n = g.texels(), d = static_cast<std::size_t>(g.directions);
  return n * (d * (sizeof(float) + sizeof(std::uint16_t)) + sizeof(Vec3) + sizeof(float) + 2);
}

GeometryCache::Result GeometryCache::get(const ServedTerrain& terrain, int level) {
  const Key key{terrain.name(), level};
  std::promise<std::shared_ptr<const LightingGeometry>> promise;
  std::shared_future<std::shared_ptr<const LightingGeometry>> future;
  bool compute = false;
  {
    std::lock_guard lock(mutex_);
    auto it = entries_.find(key);
    if (it != entries_.end()) {
      lru_.splice(lru_.begin(), lru_, it->second.lru);
      future = it->second.future;
    } else {
      Entry e;
      e.future = promise.get_future().share();
      lru_.push_front(key);
      e.lru = lru_.begin();
      future = e.future;
      entries_.emplace(key, std::move(e));
      ++computations_;
      compute = true;
    }
  }
  if (!compute) return {future.get(), true, 0};  // waits (unlocked) if another computes it
  // This request computes; others asking meanwhile wait on the future.
  const auto t0 = std::chrono::steady_clock::now();
  try {
    const Heightfield& f = terrain.level(level);
    HorizonOptions o;
    o.directions = terrain.directions();
    o.curvature = terrain.source().georef.hasCrs();
    std::optional<HorizonField> horizons;
    std::string diskKey;
    if (disk_) {
      diskKey = horizonKey(terrain.name(), level, f, o);
      horizons = disk_->load(diskKey, o.directions, f.width(), f.height());
      if (horizons) ++diskHits_;
    }
    if (!horizons) {
      horizons = makeHorizonMethod("sweep")->compute(f, o, executor_);
      if (disk_) disk_->store(diskKey, *horizons);
    }
    auto g = std::make_shared<const LightingGeometry>(f, std::move(*horizons), executor_);
    const std::size_t size = footprint(*g);
    promise.set_value(g);
    std::lock_guard lock(mutex_);
    auto it = entries_.find(key);
    if (it != entries_.end()) {
      it->second.bytes = size;
      bytes_ += size;
    }
    evict();
    return {g, false, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()};
  } catch (...) {
    promise.set_exception(std::current_exception());
    std::lock_guard lock(mutex_);
    auto it = entries_.find(key);
    if (it != entries_.end()) {
      lru_.erase(it->second.lru);
      entries_.erase(it);
    }
    throw;
  }
}

void GeometryCache::evict() {
  // Drop least recently used, finished entries until within budget; the most recent stays
  // even if it alone exceeds the budget (requests hold their own references).
  while (bytes_ > budget_ && lru_.size() > 1) {
    const Key victim = lru_.back();
    auto it = entries_.find(victim);
    if (it == entries_.end() || it->second.bytes == 0) break;  // still computing
    bytes_ -= it->second.bytes;
    lru_.pop_back();
    entries_.erase(it);
  }
}

std::size_t GeometryCache::bytes() const {
  std::lock_guard lock(mutex_);
  return bytes_;
}

int GeometryCache::computations() const {
  std::lock_guard lock(mutex_);
  return computations_;
}

void TerrainRegistry::add(std::unique_ptr<ServedTerrain> terrain) {
  const std::string name = terrain->name();
  terrains_[name] = std::move(terrain);
}

const ServedTerrain* TerrainRegistry::find(const std::string& name) const {
  auto it = terrains_.find(name);
  return it == terrains_.end() ? nullptr : it->second.get();
}

std::vector<const ServedTerrain*> TerrainRegistry::all() const {
  std::vector<const ServedTerrain*> out;
  for (const auto& [name, t] : terrains_) out.push_back(t.get());
  return out;
}

}  // namespace terralux::service
