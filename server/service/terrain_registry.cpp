#include "service/terrain_registry.h"

#include <chrono>
#include <cmath>
#include <memory>
#include <optional>
#include <tuple>

#include "engine/far_field.h"
#include "engine/horizon.h"
#include "engine/window_lighting.h"

namespace terralux::service {


namespace {

LevelShape shapeOf(const Heightfield& f) { return {f.width(), f.height(), f.dx(), f.dy()}; }

LevelShape halved(const LevelShape& s) {
  return {(s.width + 1) / 2, (s.height + 1) / 2, s.dx * 2, s.dy * 2};
}

Heightfield crop(const Heightfield& f, const Window& w) { return f.crop(w.x0, w.y0, w.w, w.h); }

}  // namespace

ServedTerrain::ServedTerrain(std::string name, geo::Terrain terrain, const TerrainOptions& options)
    : name_(std::move(name)),
      description_(std::move(terrain.description)),
      georef_(std::move(terrain.georef)),
      options_(options) {
  held_.push_back(std::move(terrain.field));
  while (std::max(held_.back().width(), held_.back().height()) > options_.tile_size + 1)
    held_.push_back(halveResolution(held_.back()));
  for (const Heightfield& f : held_) shapes_.push_back(shapeOf(f));
  finish();
}

ServedTerrain::ServedTerrain(std::string name, std::shared_ptr<const geo::RasterSource> raster,
                             const TerrainOptions& options)
    : name_(std::move(name)),
      description_(raster->path() + " (windowed)"),
      georef_(raster->georef()),
      options_(options),
      raster_(std::move(raster)) {
  shapes_.push_back({raster_->width(), raster_->height(), raster_->dx(), raster_->dy()});
  while (std::max(shapes_.back().width, shapes_.back().height) > options_.tile_size + 1)
    shapes_.push_back(halved(shapes_.back()));
  firstHeld_ = 0;
  while (firstHeld_ + 1 < levels() &&
         static_cast<std::size_t>(shapes_[firstHeld_].width) * shapes_[firstHeld_].height *
                 sizeof(float) > options_.coarse_bytes)
    ++firstHeld_;
  const LevelShape& s = shapes_[firstHeld_];
  CoarseLevel first = readCoarseLevel(*raster_, firstHeld_, s.width, s.height, s.dx, s.dy,
                                      options_.whole_read_cells);
  coarseSource_ = first.source;
  if (coarseSource_ != CoarseSource::kHalved)
    description_ += std::string(", coarse levels ") + describe(coarseSource_);
  const auto range = first.range;
  held_.push_back(std::move(first.field));
  while (static_cast<int>(held_.size()) + firstHeld_ < levels())
    held_.push_back(halveResolution(held_.back()));
  finish();
  for (const Heightfield& f : held_) {
    heldDigest_ = hashBytes(f.heights().data(), f.size() * sizeof(float), heldDigest_);
    heldDigest_ = hashBytes(f.voidMask().data(), f.size(), heldDigest_);
    const double cell[2] = {f.dx(), f.dy()};
    heldDigest_ = hashBytes(cell, sizeof cell, heldDigest_);
  }
  if (std::isfinite(range.first)) {
    minHeight_ = range.first;
    maxHeight_ = range.second;
  }
}

void ServedTerrain::finish() {
  for (std::size_t i = 0; i < held_.size(); ++i)
    farField_.push_back({&held_[i], 1 << (firstHeld_ + static_cast<int>(i))});
  // Windowed terrains then take the range of the base samples read while building it.
  measureHeights();
  convergenceDeg_ = geo::meridianConvergenceDeg(georef_, shapes_[0].width, shapes_[0].height);
}

void ServedTerrain::measureHeights() {
  const Heightfield& f = held_.front();
  double lo = INFINITY, hi = -INFINITY;
  for (std::size_t i = 0; i < f.size(); ++i) {
    if (f.voidMask()[i]) continue;
    lo = std::min<double>(lo, f.heights()[i]);
    hi = std::max<double>(hi, f.heights()[i]);
  }
  if (!std::isfinite(lo)) lo = hi = 0;  // all voids
  minHeight_ = lo;
  maxHeight_ = hi;
}

Heightfield ServedTerrain::heights(int level, const Window& w, std::uint64_t* version) const {
  if (level >= firstHeld_) {
    std::shared_lock lock(editMutex_);
    if (version) *version = version_.load();
    return crop(heldLevel(level), w);
  }
  if (version) *version = version_.load();  // windowed levels are never edited
  return readLevelWindow(*raster_, level, w);
}

std::vector<SampleRect> ServedTerrain::applyEdit(const HeightEdit& edit) {
  if (windowed())
    throw InvalidInput("terrain '" + name_ + "' is served windowed from " + raster_->path() +
                       " and is read-only; edit the raster instead");
  Heightfield next = terralux::applyEdit(held_[0], edit);  // validates the edit
  std::vector<SampleRect> dirty(held_.size());
  dirty[0] = changedSamples(held_[0], next);
  held_[0] = std::move(next);
  for (std::size_t l = 1; l < held_.size(); ++l) {
    Heightfield coarser = halveResolution(held_[l - 1]);
    dirty[l] = changedSamples(held_[l], coarser);
    held_[l] = std::move(coarser);
  }
  measureHeights();
  // The digest chains the edit itself (rectangle, mode, values) onto the previous one.
  const std::int32_t head[5] = {edit.rect.x0, edit.rect.y0, edit.rect.x1, edit.rect.y1,
                                static_cast<std::int32_t>(edit.mode)};
  std::uint64_t digest = hashBytes(head, sizeof head, digest_.load() + 1);
  digest = hashBytes(edit.values.data(), edit.values.size() * sizeof(float), digest);
  digest_ = digest;
  ++version_;
  return dirty;
}

int ServedTerrain::tilesX(int level) const {
  return std::max(1, (shapes_[level].width - 1 + options_.tile_size - 1) / options_.tile_size);
}

int ServedTerrain::tilesY(int level) const {
  return std::max(1, (shapes_[level].height - 1 + options_.tile_size - 1) / options_.tile_size);
}

Window ServedTerrain::tileWindow(int level, int x, int y) const {
  const LevelShape& f = shapes_[level];
  const int t = options_.tile_size;
  const int x0 = x * t, y0 = y * t;
  return {x0, y0, std::min(t + 1, f.width - x0), std::min(t + 1, f.height - y0)};
}

std::unique_ptr<ServedTerrain> makeDemoTerrain(const std::string& name, const TerrainSpec& spec,
                                               const TerrainOptions& options) {
  geo::Terrain t;
  t.field = generateTerrain(spec);
  t.georef.geotransform = {0, spec.cell_size, 0, 0, 0, -spec.cell_size};
  t.description = "embedded demo terrain, seed " + std::to_string(spec.seed);
  return std::make_unique<ServedTerrain>(name, std::move(t), options);
}

std::size_t footprint(std::size_t texels, int directions) {
  const auto d = static_cast<std::size_t>(directions);
  return texels * (d * (sizeof(float) + sizeof(std::uint16_t)) + sizeof(Vec3) + sizeof(float) + 2);
}

std::size_t footprint(const LightingGeometry& g) { return footprint(g.texels(), g.directions); }

HorizonOptions horizonOptionsFor(const ServedTerrain& terrain) {
  HorizonOptions o;
  o.directions = terrain.directions();
  o.curvature = terrain.georef().hasCrs();
  o.azimuth_offset = -radians(terrain.convergenceDeg());  // direction k: true azimuth k 360 / D
  return o;
}

namespace {

// A tile's geometry covers the tile and tileMargin() around it (clipped to the level).
Window geometryRegion(const ServedTerrain& terrain, int level, const Window& t) {
  const LevelShape& s = terrain.shape(level);
  const int m = GeometryCache::tileMargin();
  const int x0 = std::max(0, t.x0 - m), y0 = std::max(0, t.y0 - m);
  return {x0, y0, std::min(s.width, t.x0 + t.w + m) - x0, std::min(s.height, t.y0 + t.h + m) - y0};
}

// What a per-tile geometry sees: the near window (its region grown by the apron) and, beyond
// it, the far field's levels. Held by pointer: the levels point into it.
struct TileSurroundings {
  Window near;
  Heightfield nearField;
  int factor = 1;                    // base samples per sample of the tile's level
  std::vector<Heightfield> windows;  // clipmap windows of the levels not held
  std::vector<HeightLevel> levels;   // finest first: nearField, windows, held levels
  FarFieldOptions far;
};

template <class LevelWindow>
std::unique_ptr<TileSurroundings> tileSurroundings(const ServedTerrain& terrain, int level,
                                                   const Window& region,
                                                   const LevelWindow& levelWindow) {
  auto out = std::make_unique<TileSurroundings>();
  const LevelShape& s = terrain.shape(level);
  const int margin = GeometryCache::tileMargin();
  const int apron = std::max(terrain.options().apron, margin + 1);
  const int nx0 = std::max(0, region.x0 - apron), ny0 = std::max(0, region.y0 - apron);
  out->near = {nx0, ny0, std::min(s.width, region.x0 + region.w + apron) - nx0,
               std::min(s.height, region.y0 + region.h + apron) - ny0};
  out->nearField = levelWindow(level, out->near);
  out->factor = 1 << level;
  // The region lies at least (apron - margin) samples inside the near window.
  out->far.near_distance = (apron - margin) * std::min(s.dx, s.dy);
  // A clipmap for the far field: the near window itself, then for each level not held a
  // window reaching kClipReach of its samples beyond the region (where the far field
  // moves on to the next level), then the held levels.
  constexpr int kClipReach = 160;
  out->windows.reserve(terrain.levels());
  for (int m = level; m < terrain.levels(); ++m) {
    if (m >= terrain.firstHeldLevel()) {
      out->levels.push_back({&terrain.heldLevel(m), 1 << m});
      continue;
    }
    if (m == level) {
      out->levels.push_back({&out->nearField, out->factor, out->near.x0, out->near.y0});
      continue;
    }
    const int shift = m - level;
    const LevelShape& sm = terrain.shape(m);
    const int x0 = std::max(0, (region.x0 >> shift) - kClipReach);
    const int y0 = std::max(0, (region.y0 >> shift) - kClipReach);
    const Window w{x0, y0,
                   std::min(sm.width, ((region.x0 + region.w) >> shift) + kClipReach + 1) - x0,
                   std::min(sm.height, ((region.y0 + region.h) >> shift) + kClipReach + 1) - y0};
    out->windows.push_back(levelWindow(m, w));
    out->levels.push_back({&out->windows.back(), 1 << m, w.x0, w.y0});
  }
  return out;
}

}  // namespace

std::shared_ptr<const LightingGeometry> GeometryCache::compute(const ServedTerrain& terrain,
                                                               const Key& key,
                                                               const Window& region) {
  HorizonOptions o = horizonOptionsFor(terrain);
  const auto* planned = std::get_if<PlannedDirections>(&key.work);
  if (planned) o.directions = planned->count;
  const bool far = !planned || planned->far_field;
  // Windows of a level: held levels are cropped directly (the caller holds the edit lock of
  // an in-memory terrain), the others read from the raster.
  auto levelWindow = [&](int level, const Window& w) {
    return level >= terrain.firstHeldLevel() ? crop(terrain.heldLevel(level), w)
                                             : terrain.heights(level, w);
  };
  if (std::holds_alternative<FlatTile>(key.work)) {
    // Planned flat, with nothing rising above it: no horizon work; each texel's horizon is
    // its own tangent plane, which is what a sweep finds on such ground.
    const Heightfield field = levelWindow(key.level, region);
    HorizonField none(terrain.directions(), field.width(), field.height(), o.azimuth_offset);
    const auto normals = computeNormals(field);
    for (int k = 0; k < none.directions(); ++k) {
      const double sa = std::sin(none.azimuth(k)), ca = std::cos(none.azimuth(k));
      for (std::size_t i = 0; i < field.size(); ++i) {
        const Vec3& n = normals[i];
        none.plane(k)[i] = field.voidMask()[i]
                               ? NAN
                               : static_cast<float>(std::atan(-(n.x * sa + n.y * ca) / n.z));
      }
    }
    return std::make_shared<const LightingGeometry>(field, std::move(none), executor_);
  }
  if (!key.tile) {
    const Heightfield& f = terrain.heldLevel(key.level);
    std::optional<HorizonField> horizons;
    std::string diskKey;
    if (disk_) {
      diskKey = horizonKey(terrain.name(), key.level, f, o, method_->name());
      horizons = disk_->load(diskKey, o.directions, f.width(), f.height());
      if (horizons) ++diskHits_;
    }
    if (!horizons) {
      horizons = method_->compute(f, o, executor_);
      if (disk_) disk_->store(diskKey, *horizons);
    }
    return std::make_shared<const LightingGeometry>(f, std::move(*horizons), executor_);
  }
  // A windowed tile: the near field from the region grown by the apron, the far field beyond.
  const auto around = tileSurroundings(terrain, key.level, region, levelWindow);
  const Heightfield field = crop(around->nearField, {region.x0 - around->near.x0,
                                                     region.y0 - around->near.y0, region.w,
                                                     region.h});
  std::optional<HorizonField> horizons;
  std::string diskKey;
  if (disk_) {
    // The far field reads the clipmap windows and the held levels, from the window's place.
    std::uint64_t context = 0;
    if (far) {
      context = terrain.heldLevelsDigest();
      for (const Heightfield& w : around->windows) {
        context = hashBytes(w.heights().data(), w.size() * sizeof(float), context);
        context = hashBytes(w.voidMask().data(), w.size(), context);
      }
      const double where[6] = {static_cast<double>(around->near.x0),
                               static_cast<double>(around->near.y0),
                               static_cast<double>(around->factor), around->far.near_distance,
                               static_cast<double>(around->far.steps_per_octave),
                               static_cast<double>(around->far.spacing)};
      context = hashBytes(where, sizeof where, context);
    }
    diskKey = horizonKey(terrain.name() + "/" + std::to_string(key.tile->first) + "," +
                             std::to_string(key.tile->second) + (far ? "" : "/near"),
                         key.level, around->nearField, o, method_->name(), context);
    horizons = disk_->load(diskKey, o.directions, region.w, region.h);
    if (horizons) ++diskHits_;
  }
  if (!horizons) {
    const std::vector<HeightLevel> none;  // a plan that leaves the far field out
    horizons = nearAndFarHorizons(*method_, around->nearField, region.x0 - around->near.x0,
                                  region.y0 - around->near.y0, region.w, region.h,
                                  around->near.x0 * around->factor,
                                  around->near.y0 * around->factor, around->factor,
                                  far ? around->levels : none, around->far, o, executor_);
    if (disk_) disk_->store(diskKey, *horizons);
  }
  return std::make_shared<const LightingGeometry>(field, std::move(*horizons), executor_);
}

TilePlan GeometryCache::plan(const ServedTerrain& terrain, int level, int x, int y,
                            double toleranceDeg) {
  // Pilots are kept per tile, not per tolerance: any number of tolerances costs one pilot
  // per tile, and a tolerance below what a tile can get is clamped (choosePlan), so tiny
  // ones share the plan, and the geometry, at the ladder's top.
  const auto key = std::make_tuple(terrain.name(), level, x, y);
  std::vector<TilePilot> levelPilots;  // in memory: every tile's, row by row
  {
    std::lock_guard lock(mutex_);
    if (terrain.windowed()) {
      if (auto it = pilots_.find(key); it != pilots_.end())
        return choosePlan(it->second, toleranceDeg);
    } else if (pilots_.count(std::make_tuple(terrain.name(), level, 0, 0))) {
      for (int ty = 0; ty < terrain.tilesY(level); ++ty)
        for (int tx = 0; tx < terrain.tilesX(level); ++tx)
          levelPilots.push_back(pilots_.at(std::make_tuple(terrain.name(), level, tx, ty)));
    }
  }
  // The pilot sees what the tile's geometry will (get's region, its apron and far field),
  // under the edit lock as compute reads it.
  auto pilotOne = [&](int tx, int ty) {
    ++pilots_run_;
    const Window t = terrain.tileWindow(level, tx, ty);
    const auto around = tileSurroundings(terrain, level, geometryRegion(terrain, level, t),
                                         [&](int m, const Window& w) {
                                           return m >= terrain.firstHeldLevel()
                                                      ? crop(terrain.heldLevel(m), w)
                                                      : terrain.heights(m, w);
                                         });
    const FarFieldSource far{&around->levels, double(around->near.x0 * around->factor),
                             double(around->near.y0 * around->factor), around->factor,
                             around->far};
    return pilotTile(around->nearField, t.x0 - around->near.x0, t.y0 - around->near.y0, t.w,
                     t.h, terrain.maxHeight(), horizonOptionsFor(terrain), &far, &executor_);
  };
  if (terrain.windowed()) {
    const TilePilot p = pilotOne(x, y);
    std::lock_guard lock(mutex_);
    pilots_[key] = p;
    return choosePlan(p, toleranceDeg);
  }
  if (levelPilots.empty()) {
    std::shared_lock editLock(terrain.editMutex());
    for (int ty = 0; ty < terrain.tilesY(level); ++ty)
      for (int tx = 0; tx < terrain.tilesX(level); ++tx) levelPilots.push_back(pilotOne(tx, ty));
    editLock.unlock();
    std::lock_guard lock(mutex_);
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
    if (footprint(texels, d) <= budget_ / 2) mostDirections = d;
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

GeometryCache::Result GeometryCache::get(const ServedTerrain& terrain, int level, int x, int y,
                                         const HorizonWork& work) {
  Key key{terrain.name(), level, std::nullopt, work};
  // The far field can only be left out of a windowed tile's own geometry.
  if (auto* p = std::get_if<PlannedDirections>(&key.work); p && !terrain.windowed())
    p->far_field = true;
  Window region{0, 0, terrain.shape(level).width, terrain.shape(level).height};
  // Per tile: windowed terrains, and flat tiles; in memory, a count of directions is a
  // whole-level geometry of its own.
  if (terrain.windowed() || std::holds_alternative<FlatTile>(work)) {
    key.tile = std::make_pair(x, y);
    region = geometryRegion(terrain, level, terrain.tileWindow(level, x, y));
  }
  std::promise<Versioned> promise;
  std::shared_future<Versioned> future;
  bool mustCompute = false;
  {
    std::lock_guard lock(mutex_);
    auto it = entries_.find(key);
    if (it != entries_.end()) {
      lru_.splice(lru_.begin(), lru_, it->second.lru);
      future = it->second.future;
    } else {
      Entry e;
      e.future = promise.get_future().share();
      e.x0 = region.x0;
      e.y0 = region.y0;
      lru_.push_front(key);
      e.lru = lru_.begin();
      future = e.future;
      entries_.emplace(key, std::move(e));
      ++computations_;
      mustCompute = true;
    }
  }
  if (!mustCompute) {
    const Versioned v = future.get();  // waits, unlocked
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
    auto g = compute(terrain, key, region);
    const std::size_t size = footprint(*g);
    promise.set_value({g, version});
    if (editLock.owns_lock()) editLock.unlock();
    std::lock_guard lock(mutex_);
    auto it = entries_.find(key);
    if (it != entries_.end()) {
      it->second.bytes = size;
      bytes_ += size;
    }
    evict();
    return {g, region.x0, region.y0, false,
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(),
            version};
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

int GeometryCache::clear(const std::string& terrain, bool tilesOnly) {
  std::lock_guard lock(mutex_);
  for (auto it = pilots_.begin(); it != pilots_.end();)
    it = terrain.empty() || std::get<0>(it->first) == terrain ? pilots_.erase(it) : std::next(it);
  int dropped = 0;
  for (auto it = entries_.begin(); it != entries_.end();) {
    // tilesOnly drops entries still being computed too: one may have read the old heights
    // just before the edit (its requester still gets it; the cache keeps no stale copy).
    if ((terrain.empty() || it->first.terrain == terrain) &&
        (tilesOnly ? !std::holds_alternative<TerrainDirections>(it->first.work)
                   : it->second.bytes > 0)) {
      bytes_ -= it->second.bytes;
      lru_.erase(it->second.lru);
      it = entries_.erase(it);
      ++dropped;
    } else {
      ++it;
    }
  }
  return dropped;
}

int GeometryCache::tileMargin() { return relightApron(LightingParams{}); }

int GeometryCache::dropTerrain(const std::string& terrain) {
  std::lock_guard lock(mutex_);
  for (auto it = pilots_.begin(); it != pilots_.end();)
    it = std::get<0>(it->first) == terrain ? pilots_.erase(it) : std::next(it);
  int dropped = 0;
  for (auto it = entries_.begin(); it != entries_.end();) {
    if (it->first.terrain != terrain) {
      ++it;
      continue;
    }
    bytes_ -= it->second.bytes;
    lru_.erase(it->second.lru);
    it = entries_.erase(it);
    ++dropped;
  }
  return dropped;
}

std::shared_ptr<const LightingGeometry> GeometryCache::cachedLevel(const std::string& terrain,
                                                                   int level) {
  std::lock_guard lock(mutex_);
  auto it = entries_.find(Key{terrain, level, std::nullopt, TerrainDirections{}});
  if (it == entries_.end() ||
      it->second.future.wait_for(std::chrono::seconds(0)) != std::future_status::ready)
    return nullptr;
  try {
    return it->second.future.get().geometry;
  } catch (...) {
    return nullptr;  // a failed computation; it is dropped by its requester
  }
}

void GeometryCache::replaceLevel(const std::string& terrain, int level,
                                 std::shared_ptr<const LightingGeometry> geometry,
                                 std::uint64_t version) {
  std::promise<Versioned> ready;
  const std::size_t size = footprint(*geometry);
  ready.set_value({std::move(geometry), version});
  std::lock_guard lock(mutex_);
  const Key key{terrain, level, std::nullopt, TerrainDirections{}};
  auto it = entries_.find(key);
  if (it == entries_.end()) {
    lru_.push_front(key);
    it = entries_.emplace(key, Entry{}).first;
    it->second.lru = lru_.begin();
  }
  bytes_ += size - it->second.bytes;
  it->second.future = ready.get_future().share();
  it->second.bytes = size;
  evict();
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

ServedTerrain* TerrainRegistry::find(const std::string& name) {
  auto it = terrains_.find(name);
  return it == terrains_.end() ? nullptr : it->second.get();
}

std::vector<const ServedTerrain*> TerrainRegistry::all() const {
  std::vector<const ServedTerrain*> out;
  for (const auto& [name, t] : terrains_) out.push_back(t.get());
  return out;
}

}  // namespace terralux::service
