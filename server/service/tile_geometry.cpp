#include "service/tile_geometry.h"

#include <cmath>

#include "engine/east_west_wrap.h"
#include "engine/far_field.h"
#include "engine/window_lighting.h"

namespace terralux::service {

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

int tileMargin() { return relightApron(LightingParams{}); }

namespace {

// [x0, x0 + w) grown by `grow` each side: within [0, size) or, on a level that closes
// east-west, past its sides (unless that would be more than the whole level).
std::pair<int, int> grown(int x0, int w, int grow, int size, bool wraps) {
  if (wraps && w + 2 * grow < size) return {x0 - grow, w + 2 * grow};
  const int a = std::max(0, x0 - grow);
  return {a, std::min(size, x0 + w + grow) - a};
}

}  // namespace

Window geometryRegion(const ServedTerrain& terrain, int level, const Window& t) {
  const LevelShape& s = terrain.shape(level);
  const int m = tileMargin();
  const auto [x0, w] = grown(t.x0, t.w, m, s.width, terrain.closesEastWest(level));
  const int y0 = std::max(0, t.y0 - m);
  return {x0, y0, w, std::min(s.height, t.y0 + t.h + m) - y0};
}

namespace {

// Windows of a level: held levels are cropped directly (the caller holds the edit lock of
// an in-memory terrain: heights() would take it again), the others read from the raster.
Heightfield levelWindow(const ServedTerrain& terrain, int level, const Window& w) {
  return level >= terrain.firstHeldLevel() ? terrain.heldWindow(level, w)
                                           : terrain.heights(level, w);
}

// it, the far field's levels. Held by pointer: the levels point into it.
struct TileSurroundings {
  Window near;
  Heightfield nearField;
  int factor = 1;                    // base samples per sample of the tile's level
  std::vector<Heightfield> windows;  // clipmap windows of the levels not held
  std::vector<HeightLevel> levels;   // finest first: nearField, windows, held levels
  FarFieldOptions far;
};

std::unique_ptr<TileSurroundings> tileSurroundings(const ServedTerrain& terrain, int level,
                                                   const Window& region) {
  auto out = std::make_unique<TileSurroundings>();
  const LevelShape& s = terrain.shape(level);
  const int margin = tileMargin();
  const int apron = std::max(terrain.options().apron, margin + 1);
  const auto [nx0, nw] = grown(region.x0, region.w, apron, s.width, terrain.closesEastWest(level));
  const int ny0 = std::max(0, region.y0 - apron);
  out->near = {nx0, ny0, nw, std::min(s.height, region.y0 + region.h + apron) - ny0};
  out->nearField = levelWindow(terrain, level, out->near);
  out->factor = 1 << level;
  // The region lies at least (apron - margin) samples inside the near window.
  out->far.near_distance = (apron - margin) * std::min(s.dx, s.dy);
  out->far.paths = terrain.farRays();
  // A clipmap for the far field: the near window itself, then for each level not held a
  // window reaching kClipReach of its samples beyond the region (where the far field
  // moves on to the next level), then the held levels.
  constexpr int kClipReach = 160;
  out->windows.reserve(terrain.levels());
  for (int m = level; m < terrain.levels(); ++m) {
    // A level that closes east-west wraps (HeightLevel::wrap): rays go on past the seam.
    const int wrap = terrain.closesEastWest(m) ? terrain.shape(m).width : 0;
    if (m >= terrain.firstHeldLevel()) {
      out->levels.push_back({&terrain.heldLevel(m), 1 << m, 0, 0, wrap});
      continue;
    }
    if (m == level) {
      out->levels.push_back({&out->nearField, out->factor, out->near.x0, out->near.y0, wrap});
      continue;
    }
    const int shift = m - level;
    const LevelShape& sm = terrain.shape(m);
    // >> rounds towards minus infinity: a region past the west side stays past it.
    const int rx0 = region.x0 >> shift, rx1 = ((region.x0 + region.w) >> shift) + 1;
    const auto [x0, w] = grown(rx0, rx1 - rx0, kClipReach, sm.width, wrap > 0);
    const int y0 = std::max(0, (region.y0 >> shift) - kClipReach);
    const Window win{x0, y0, w,
                     std::min(sm.height, ((region.y0 + region.h) >> shift) + kClipReach + 1) - y0};
    out->windows.push_back(levelWindow(terrain, m, win));
    out->levels.push_back({&out->windows.back(), 1 << m, win.x0, win.y0, wrap});
  }
  return out;
}

}  // namespace

ComputedGeometry computeGeometry(const ServedTerrain& terrain, int level,
                                 const std::optional<std::pair<int, int>>& tile,
                                 const HorizonWork& work, const Window& region,
                                 const HorizonMethod& method, Executor& executor,
                                 SharedHorizons& shared) {
  HorizonOptions o = horizonOptionsFor(terrain);
  const auto* planned = std::get_if<PlannedDirections>(&work);
  if (planned) o.directions = planned->count;
  const bool far = !planned || planned->far_field;
  if (std::holds_alternative<FlatTile>(work)) {
    // Planned flat, with nothing rising above it: no horizon work; each texel's horizon is
    // its own tangent plane, which is what a sweep finds on such ground.
    const Heightfield field = levelWindow(terrain, level, region);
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
    return {std::make_shared<const LightingGeometry>(field, std::move(none), executor), false};
  }
  if (!tile) {
    const Heightfield& f = terrain.heldLevel(level);
    const bool wraps = terrain.closesEastWest(level);
    const EastWestWrap wrapping(method);
    const HorizonMethod& levelMethod = wraps ? wrapping : method;
    const std::string diskKey =
        shared.cached() ? horizonKey(terrain.name(), level, f, o, levelMethod.name()) : "";
    auto [horizons, fromDisk] = shared.obtain(diskKey, o.directions, f.width(), f.height(),
                                              [&] { return levelMethod.compute(f, o, executor); });
    if (wraps)  // normals (and so SVF) from both sides of the seam
      return {std::make_shared<const LightingGeometry>(
                  LightingGeometry(wrapColumns(f, 1), wrapColumns(horizons, 1), executor)
                      .window(1, 0, f.width(), f.height())),
              fromDisk};
    return {std::make_shared<const LightingGeometry>(f, std::move(horizons), executor), fromDisk};
  }
  // A windowed tile: the near field from the region grown by the apron, the far field beyond.
  const auto around = tileSurroundings(terrain, level, region);
  const Heightfield field = around->nearField.crop(region.x0 - around->near.x0,
                                                  region.y0 - around->near.y0, region.w, region.h);
  std::string diskKey;
  if (shared.cached()) {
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
      // Geodesic rays give other far fields than the straight ones cached before them.
      if (around->far.paths) context = hashBytes("geodesic", 8, context);
    }
    diskKey = horizonKey(terrain.name() + "/" + std::to_string(tile->first) + "," +
                             std::to_string(tile->second) + (far ? "" : "/near"),
                         level, around->nearField, o, method.name(), context);
  }
  auto [horizons, fromDisk] = shared.obtain(diskKey, o.directions, region.w, region.h, [&] {
    const std::vector<HeightLevel> none;  // a plan that leaves the far field out
    return nearAndFarHorizons(method, around->nearField, region.x0 - around->near.x0,
                              region.y0 - around->near.y0, region.w, region.h,
                              around->near.x0 * around->factor, around->near.y0 * around->factor,
                              around->factor, far ? around->levels : none, around->far, o,
                              executor);
  });
  return {std::make_shared<const LightingGeometry>(field, std::move(horizons), executor),
          fromDisk};
}

std::vector<float> horizonAlong(const ServedTerrain& terrain, int level,
                                const std::optional<std::pair<int, int>>& tile,
                                const HorizonWork& work, const Window& region, double azimuth,
                                const HorizonMethod& method, Executor& executor) {
  if (std::holds_alternative<FlatTile>(work))
    throw InvalidInput("horizonAlong: a flat tile has no horizons to sweep");
  const HorizonOptions o = horizonOptionsFor(terrain);
  if (!tile) {
    const Heightfield& f = terrain.heldLevel(level);
    if (terrain.closesEastWest(level)) return EastWestWrap(method).computeAlong(f, o, azimuth, executor);
    return method.computeAlong(f, o, azimuth, executor);
  }
  const auto* planned = std::get_if<PlannedDirections>(&work);
  const bool far = !planned || planned->far_field;
  const auto around = tileSurroundings(terrain, level, region);
  const std::vector<HeightLevel> none;
  const HorizonField h = nearAndFarHorizons(
      method, around->nearField, region.x0 - around->near.x0, region.y0 - around->near.y0,
      region.w, region.h, around->near.x0 * around->factor, around->near.y0 * around->factor,
      around->factor, far ? around->levels : none, around->far, o.turnedOnto(azimuth), executor);
  return h.planeCopy(0);
}

TilePilot pilotTileAt(const ServedTerrain& terrain, int level, int x, int y, Executor& executor) {
  const Window t = terrain.tileWindow(level, x, y);
  const auto around = tileSurroundings(terrain, level, geometryRegion(terrain, level, t));
  const FarFieldSource far{&around->levels, double(around->near.x0 * around->factor),
                           double(around->near.y0 * around->factor), around->factor,
                           around->far};
  return pilotTile(around->nearField, t.x0 - around->near.x0, t.y0 - around->near.y0, t.w, t.h,
                   terrain.maxHeight(), horizonOptionsFor(terrain), &far, &executor);
}

}  // namespace terralux::service
