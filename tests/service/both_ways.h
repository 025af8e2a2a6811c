// A terrain served both ways for the service tests: held in memory whole, and windowed (read
// a tile at a time, the far field from coarse levels), from the same GeoTIFF.
#pragma once

#include <unistd.h>

#include <filesystem>
#include <memory>
#include <string>

#include "engine/terrain_generator.h"
#include "geo/raster_io.h"
#include "service/geometry_cache.h"
#include "service/served_terrain.h"

namespace terralux::service {

// `field` (by default a 600 x 600 fractal, seed 3) written as a GeoTIFF (local grid, 30 m),
// served both ways with tiles of 64. The windowed copy holds levels from 2 on (its coarse
// budget is 100 KiB), so levels 0 and 1 come from windowed reads.
struct BothWays {
  static Heightfield fractal() {
    TerrainSpec spec;
    spec.width = spec.height = 600;
    spec.seed = 3;
    return generateTerrain(spec);
  }
  explicit BothWays(const Heightfield& f = fractal())
      : pool(2), memoryCache(1u << 30, pool), windowedCache(1u << 30, pool) {
    namespace fs = std::filesystem;
    path = (fs::temp_directory_path() / ("terralux-windowed-" + std::to_string(getpid()) + ".tif"))
               .string();
    geo::Georeference g;
    g.geotransform = {0, 30, 0, 0, 0, -30};
    geo::writeGeoTiff(path, f.width(), f.height(), {f.heights()}, {"height"}, g);
    TerrainOptions o;
    o.tile_size = 64;
    o.coarse_bytes = 100 << 10;
    memory = std::make_unique<ServedTerrain>("m", geo::readTerrain(path), o);
    windowed = std::make_unique<ServedTerrain>(
        "w", std::make_shared<const geo::RasterSource>(path), o);
  }
  ~BothWays() { std::filesystem::remove(path); }
  std::string path;
  ThreadPool pool;
  GeometryCache memoryCache, windowedCache;
  std::unique_ptr<ServedTerrain> memory, windowed;
};

}  // namespace terralux::service
