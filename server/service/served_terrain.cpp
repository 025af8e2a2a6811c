#include "service/served_terrain.h"

#include <cmath>
#include <memory>

#include "geo/geodesic_rays.h"
#include "service/disk_cache.h"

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
  wraps_ = geo::wrapsEastWest(georef_, shapes_[0].width);
  const auto& g = georef_.geotransform;
  if (georef_.geographic && g[2] == 0 && g[4] == 0)  // north up: rotated grids keep straight rays
    farRays_ = std::make_unique<const geo::GeodesicRays>(g, shapes_[0].height);
  for (std::size_t i = 0; i < held_.size(); ++i) {
    const int level = firstHeld_ + static_cast<int>(i);
    farField_.push_back({&held_[i], 1 << level, 0, 0,
                         closesEastWest(level) ? held_[i].width() : 0});
  }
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
  hasHeights_ = std::isfinite(lo);
  if (!hasHeights_) lo = hi = 0;  // all voids
  minHeight_ = lo;
  maxHeight_ = hi;
}

Heightfield ServedTerrain::heldWindow(int level, const Window& w) const {
  const Heightfield& f = heldLevel(level);
  if (!closesEastWest(level)) return crop(f, w);
  return joinWrapped(w.x0, w.w, f.width(),
                     [&](int x, int n) { return f.crop(x, w.y0, n, w.h); });
}

Heightfield ServedTerrain::heights(int level, const Window& w, std::uint64_t* version) const {
  if (level >= firstHeld_) {
    std::shared_lock lock(editMutex_);
    if (version) *version = version_.load();
    return heldWindow(level, w);
  }
  if (version) *version = version_.load();  // windowed levels are never edited
  return readClipmapWindow(*raster_, level, w, options_.whole_read_cells,
                           closesEastWest(level));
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

std::unique_ptr<ServedTerrain> ServedTerrain::withHeights(std::string name,
                                                         std::vector<float> heights,
                                                         std::uint64_t version,
                                                         std::uint64_t digest) const {
  if (windowed()) throw InvalidInput("withHeights: terrain '" + name_ + "' is windowed");
  const Heightfield& base = held_.front();
  geo::Terrain t;
  t.field = Heightfield(base.width(), base.height(), base.dx(), base.dy(), std::move(heights));
  t.georef = georef_;
  t.description = description_ + ", voids filled";
  auto copy = std::make_unique<ServedTerrain>(std::move(name), std::move(t), options_);
  copy->version_ = version;
  copy->digest_ = digest;
  return copy;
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

}  // namespace terralux::service
