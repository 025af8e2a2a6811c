// Windowed terrains (read a tile at a time, far field from coarse levels) against the same
// raster held in memory whole: equal heights at every level, close horizons and lightmaps.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <set>

#include "engine/lightmap.h"
#include "engine/terrain_generator.h"
#include "geo/raster_io.h"
#include "service/tile_service.h"

namespace terralux::service {
namespace {

namespace fs = std::filesystem;

// A 600 x 600 fractal written as a GeoTIFF (local grid, 30 m), served both ways with tiles
// of 64. The windowed copy holds levels from 2 on (its coarse budget is 100 KiB), so levels
// 0 and 1 come from windowed reads.
struct BothWays {
  BothWays() : pool(2), memoryCache(1u << 30, pool), windowedCache(1u << 30, pool) {
    TerrainSpec spec;
    spec.width = spec.height = 600;
    spec.seed = 3;
    const Heightfield f = generateTerrain(spec);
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
  ~BothWays() { fs::remove(path); }
  std::string path;
  ThreadPool pool;
  GeometryCache memoryCache, windowedCache;
  std::unique_ptr<ServedTerrain> memory, windowed;
};

TEST(WindowedTerrain, HeightsEqualTheWholeRasterAtEveryLevel) {
  BothWays b;
  ASSERT_TRUE(b.windowed->windowed());
  EXPECT_EQ(b.windowed->firstHeldLevel(), 2);
  ASSERT_EQ(b.windowed->levels(), b.memory->levels());
  for (int l = 0; l < b.memory->levels(); ++l) {
    ASSERT_EQ(b.windowed->tilesX(l), b.memory->tilesX(l));
    for (int ty = 0; ty < b.memory->tilesY(l); ++ty)
      for (int tx = 0; tx < b.memory->tilesX(l); ++tx) {
        const Window w = b.memory->tileWindow(l, tx, ty);
        const Heightfield a = b.memory->heights(l, w), c = b.windowed->heights(l, w);
        for (std::size_t i = 0; i < a.size(); ++i)
          ASSERT_EQ(a.heights()[i], c.heights()[i]) << "level " << l << " tile " << tx << "," << ty;
      }
  }
  EXPECT_DOUBLE_EQ(b.windowed->minHeight(), b.memory->minHeight());
}

// Horizons of every level-0 and level-1 tile within a mean of 0.1 degrees (p99 1 degree) of
// the whole-level sweep, and lightmaps (sun at 20 degrees, sky, interreflection) within 2 %
// relative RMS; the windowed geometry covers the tile and its margin only.
TEST(WindowedTerrain, TilesMatchTheWholeLevel) {
  BothWays b;
  LightingParams p;
  p.sun_azimuth = radians(120);
  p.sun_elevation = radians(20);
  for (int l = 0; l < 2; ++l) {
    std::vector<double> err;
    double sq = 0, ref = 0;
    const auto whole = b.memoryCache.get(*b.memory, l, 0, 0);
    for (int ty = 0; ty < b.memory->tilesY(l); ++ty)
      for (int tx = 0; tx < b.memory->tilesX(l); ++tx) {
        const Window w = b.memory->tileWindow(l, tx, ty);
        const auto tile = b.windowedCache.get(*b.windowed, l, tx, ty);
        EXPECT_LE(tile.geometry->width, w.w + 2 * GeometryCache::kTileMargin);
        for (int k = 0; k < 16; ++k)
          for (int r = 0; r < w.h; ++r)
            for (int c = 0; c < w.w; ++c) {
              const float a = whole.geometry->horizons.at(k, w.x0 + c, w.y0 + r);
              const float t = tile.geometry->horizons.at(k, w.x0 - tile.x0 + c, w.y0 - tile.y0 + r);
              err.push_back(degrees(std::fabs(a - t)));
            }
        const auto lm = relightTile(*whole.geometry, w, p, false);
        const auto lt = relightTile(*tile.geometry,
                                    {w.x0 - tile.x0, w.y0 - tile.y0, w.w, w.h}, p, false);
        for (std::size_t i = 0; i < lm.size(); ++i) {
          sq += std::pow(lm[i].r - lt[i].r, 2);
          ref += std::pow(lm[i].r, 2);
        }
      }
    std::sort(err.begin(), err.end());
    double mean = 0;
    for (double e : err) mean += e;
    mean /= static_cast<double>(err.size());
    const double p99 = err[static_cast<std::size_t>(0.99 * static_cast<double>(err.size() - 1))];
    const double rms = std::sqrt(sq / ref);
    std::printf("level %d: horizons mean %.4f p99 %.4f degrees; lightmap relative RMS %.4f\n", l,
                mean, p99, rms);
    EXPECT_LT(mean, 0.1);
    EXPECT_LT(p99, 1.0);
    EXPECT_LT(rms, 0.02);
  }
}

// Adaptive plans: a windowed terrain plans each tile for its own window; in memory the
// pilots see the same heights, and every tile of the level takes the count the most
// demanding needs, served from one whole-level geometry.
TEST(WindowedTerrain, AdaptivePlansPerTileWindowedAndPerLevelInMemory) {
  BothWays b;
  const int level = 1;
  const double tolerance = 1.0;
  int levelDirections = 0;
  std::set<int> windowedCounts;
  for (int ty = 0; ty < b.memory->tilesY(level); ++ty)
    for (int tx = 0; tx < b.memory->tilesX(level); ++tx) {
      const TilePlan w = b.windowedCache.plan(*b.windowed, level, tx, ty, tolerance);
      ASSERT_TRUE(w.horizons);
      EXPECT_LE(w.estimate_deg * 1.15, tolerance + 1e-9);
      windowedCounts.insert(w.directions);
      levelDirections = std::max(levelDirections, directionsFor(w.e16_deg, tolerance));
    }
  for (int ty = 0; ty < b.memory->tilesY(level); ++ty)
    for (int tx = 0; tx < b.memory->tilesX(level); ++tx) {
      const TilePlan w = b.windowedCache.plan(*b.windowed, level, tx, ty, tolerance);
      const TilePlan m = b.memoryCache.plan(*b.memory, level, tx, ty, tolerance);
      EXPECT_NEAR(m.e16_deg, w.e16_deg, 1e-9);
      EXPECT_EQ(m.directions, levelDirections);
      EXPECT_TRUE(m.far_field);
      EXPECT_LE(m.estimate_deg, w.estimate_deg + 1e-9);  // at least as many directions
    }
  std::printf("  windowed tiles chose %zu different counts; the level in memory %d\n",
              windowedCounts.size(), levelDirections);
  const auto whole = b.memoryCache.get(*b.memory, level, 1, 1, levelDirections);
  EXPECT_EQ(whole.geometry->directions, levelDirections);
  EXPECT_EQ(whole.geometry->width, b.memory->shape(level).width);
  const TilePlan w = b.windowedCache.plan(*b.windowed, level, 1, 1, tolerance);
  const auto tile = b.windowedCache.get(*b.windowed, level, 1, 1, w.directions, w.far_field);
  EXPECT_EQ(tile.geometry->directions, w.directions);
  EXPECT_LE(tile.geometry->width, 64 + 1 + 2 * GeometryCache::kTileMargin);
}

}  // namespace
}  // namespace terralux::service
