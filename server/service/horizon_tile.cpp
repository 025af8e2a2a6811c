#include "service/horizon_tile.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <mutex>
#include <shared_mutex>

#include "engine/math.h"
#include "service/tile_encoding.h"

namespace terralux::service {

namespace {

// The reply from a geometry of the cache.
void fillFrom(const GeometryCache::Result& cached, const ServedTerrain& terrain,
              const v1::GetHorizonTileRequest& request, v1::HorizonTile* response) {
  const v1::TileId& id = request.tile();
  const auto& g = cached.geometry;
  const Window w = terrain.tileWindow(id.level(), id.x(), id.y());
  *response->mutable_tile() = request.tile();
  response->set_width(w.w);
  response->set_height(w.h);
  response->set_directions(g->directions);
  response->set_terrain_version(cached.version);
  std::string& angles = *response->mutable_angles();
  const std::size_t n = static_cast<std::size_t>(w.w) * w.h;
  angles.resize(n * g->directions * (request.half_float() ? 2 : 1));
  std::string& normals = *response->mutable_normals();
  normals.resize(n * 3 * sizeof(float));
  for (int k = 0; k < g->directions; ++k)
    for (int r = 0; r < w.h; ++r)
      for (int c = 0; c < w.w; ++c) {
        const std::size_t src =
            static_cast<std::size_t>(w.y0 - cached.y0 + r) * g->width + w.x0 - cached.x0 + c;
        const std::size_t dst = static_cast<std::size_t>(r) * w.w + c;
        const float a = g->horizons.plane(k)[src];
        if (request.half_float()) {
          const std::uint16_t bits = halfBits(a);
          std::memcpy(&angles[(k * n + dst) * 2], &bits, 2);
        } else {
          const double q = std::isfinite(a) ? std::round((degrees(a) + 90) * 255 / 180) : 0;
          angles[k * n + dst] = static_cast<char>(static_cast<std::uint8_t>(std::clamp(q, 0.0, 255.0)));
        }
        if (k == 0) std::memcpy(&normals[dst * 12], &g->normals[src], 12);
      }
}

// The reply from heights `f` of the tile's window at `version`.
void fillFrom(const Heightfield& f, std::uint64_t version, const v1::TileId& tile,
              v1::ElevationTile* response) {
  const Window w{0, 0, f.width(), f.height()};
  *response->mutable_tile() = tile;
  response->set_width(w.w);
  response->set_height(w.h);
  response->set_cell_size_x(f.dx());
  response->set_cell_size_y(f.dy());
  response->set_terrain_version(version);
  response->mutable_heights()->Reserve(w.w * w.h);
  for (int r = 0; r < w.h; ++r)
    for (int c = 0; c < w.w; ++c) response->add_heights(f.isVoid(c, r) ? NAN : f.at(c, r));
  if (f.hasVoids()) {
    std::string& mask = *response->mutable_void_mask();
    mask.resize(f.size());
    for (std::size_t i = 0; i < f.size(); ++i) mask[i] = f.voidMask()[i] ? 1 : 0;
  }
}

}  // namespace

void fillHorizonTile(GeometryCache& cache, const ServedTerrain& terrain,
                     const v1::GetHorizonTileRequest& request, v1::HorizonTile* response) {
  const v1::TileId& id = request.tile();
  fillFrom(cache.get(terrain, id.level(), id.x(), id.y()), terrain, request, response);
}

void fillElevationTile(const ServedTerrain& terrain, const v1::TileId& tile,
                       v1::ElevationTile* response) {
  std::uint64_t version = 0;
  const Heightfield f =
      terrain.heights(tile.level(), terrain.tileWindow(tile.level(), tile.x(), tile.y()), &version);
  fillFrom(f, version, tile, response);
}

void fillHorizonTileWithElevation(GeometryCache& cache, const ServedTerrain& terrain,
                                  const v1::GetHorizonTileRequest& request,
                                  v1::HorizonTile* response) {
  const v1::TileId& id = request.tile();
  const Window w = terrain.tileWindow(id.level(), id.x(), id.y());
  if (id.level() < terrain.firstHeldLevel()) {  // read from the raster: never edited
    fillHorizonTile(cache, terrain, request, response);
    fillElevationTile(terrain, id, response->mutable_elevation());
    return;
  }
  for (int attempt = 0; attempt < 8; ++attempt) {
    // Computed, if it must be, outside the lock; then under it nothing changes, so a
    // geometry of the terrain's version now goes with the held heights now.
    const GeometryCache::Result cached = cache.get(terrain, id.level(), id.x(), id.y());
    std::shared_lock lock(terrain.editMutex());
    if (cached.version != terrain.version()) continue;  // an edit came between
    fillFrom(cached, terrain, request, response);
    fillFrom(terrain.heldWindow(id.level(), w), cached.version, id, response->mutable_elevation());
    return;
  }
  throw TerrainChanged("the terrain was edited 8 times while this tile was read; ask again");
}

}  // namespace terralux::service
