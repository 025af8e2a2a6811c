// Windowed terrains (read a tile at a time, far field from coarse levels) against the same
// raster held in memory whole: equal heights at every level, close horizons and lightmaps.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <set>

#include "engine/adaptive.h"
#include "engine/lightmap.h"
#include "engine/terrain_generator.h"
#include "geo/raster_io.h"
#include "service/tile_service.h"
#include "both_ways.h"
#include "test_server.h"

namespace terralux::service {
namespace {

namespace fs = std::filesystem;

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
  InlineExecutor ex;
  for (int l = 0; l < 2; ++l) {
    std::vector<double> err;
    double sq = 0, ref = 0;
    const auto whole = b.memoryCache.get(*b.memory, l, 0, 0);
    const Lightmap level = relight(*whole.geometry, p, ex);  // the engine, the level at once
    for (int ty = 0; ty < b.memory->tilesY(l); ++ty)
      for (int tx = 0; tx < b.memory->tilesX(l); ++tx) {
        const Window w = b.memory->tileWindow(l, tx, ty);
        const auto tile = b.windowedCache.get(*b.windowed, l, tx, ty);
        EXPECT_LE(tile.geometry->width, w.w + 2 * GeometryCache::tileMargin());
        for (int k = 0; k < 16; ++k)
          for (int r = 0; r < w.h; ++r)
            for (int c = 0; c < w.w; ++c) {
              const float a = whole.geometry->horizons.at(k, w.x0 + c, w.y0 + r);
              const float t = tile.geometry->horizons.at(k, w.x0 - tile.x0 + c, w.y0 - tile.y0 + r);
              err.push_back(degrees(std::fabs(a - t)));
            }
        // The tile's geometry reaches the interreflection window's 16 texels past the tile
        // (or the level's edge), so the engine lighting it whole serves the tile.
        const auto lm = cut(level.irradiance, level.width, w);
        const auto lt = cut(relight(*tile.geometry, p, ex).irradiance, tile.geometry->width,
                            {w.x0 - tile.x0, w.y0 - tile.y0, w.w, w.h});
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

// The mean error (degrees) over a window's texels and the azimuths of `truth` of max(h, 0)
// from `horizons` (the window's sample (0, 0) at its (x0, y0)), read linearly between its
// directions as lighting reads them: what a plan's tolerance bounds (adaptive.h).
double measuredError(const HorizonField& horizons, int x0, int y0, const HorizonField& truth,
                     const Window& w) {
  double sum = 0;
  for (int r = 0; r < w.h; ++r)
    for (int c = 0; c < w.w; ++c) {
      const std::size_t texel = static_cast<std::size_t>(w.y0 - y0 + r) * horizons.width() +
                                (w.x0 - x0 + c);
      for (int k = 0; k < truth.directions(); ++k)
        sum += std::fabs(std::max(horizons.interpolated(truth.azimuth(k), texel), 0.0f) -
                         std::max(truth.at(k, w.x0 + c, w.y0 + r), 0.0f));
    }
  return degrees(sum / (static_cast<double>(w.w) * w.h * truth.directions()));
}

// Adaptive plans: a windowed terrain plans each tile for its own window; in memory the
// pilots see the same heights, and every tile of the level takes one count, served from one
// whole-level geometry. Checked against the horizons themselves: each windowed tile's plan
// (directions, far field or not) meets the tolerance against a whole-level sweep of 37
// directions (exact at its own azimuths; prime, so no count shares them but north), and so
// does the level's count on every tile, while the next cheaper count of the ladder misses
// half the tolerance on some tile (the estimate is 1.08 to 1.22 times low at the 95th
// percentile, adaptive.h: a plan aimed below the tolerance by its margin is not wasteful).
TEST(WindowedTerrain, AdaptivePlansPerTileWindowedAndPerLevelInMemory) {
  BothWays b;
  const int level = 1;
  const double tolerance = 1.0;
  InlineExecutor ex;
  const Heightfield& f = b.memory->heldLevel(level);
  HorizonOptions o;  // a local grid: no curvature
  o.directions = 37;
  const HorizonField truth = makeHorizonMethod("sweep")->compute(f, o, ex);
  const int levelDirections = b.memoryCache.plan(*b.memory, level, 0, 0, tolerance).directions;
  std::set<int> windowedCounts;
  double worstWindowed = 0;
  for (int ty = 0; ty < b.memory->tilesY(level); ++ty)
    for (int tx = 0; tx < b.memory->tilesX(level); ++tx) {
      const TilePlan w = b.windowedCache.plan(*b.windowed, level, tx, ty, tolerance);
      ASSERT_TRUE(w.horizons);
      windowedCounts.insert(w.directions);
      if ((tx + ty) % 2) continue;  // half the tiles' geometry: time
      const auto tile = b.windowedCache.get(*b.windowed, level, tx, ty,
                                                PlannedDirections{w.directions, w.far_field});
      const double e = measuredError(tile.geometry->horizons, tile.x0, tile.y0, truth,
                                     b.windowed->tileWindow(level, tx, ty));
      worstWindowed = std::max(worstWindowed, e);
      EXPECT_LE(e, tolerance) << "tile " << tx << "," << ty << ": " << w.directions
                              << " directions, far field " << w.far_field;
    }
  auto levelError = [&](int directions) {  // the worst tile's, of a whole-level sweep
    HorizonOptions od;
    od.directions = directions;
    const HorizonField h = makeHorizonMethod("sweep")->compute(f, od, ex);
    double worst = 0;
    for (int ty = 0; ty < b.memory->tilesY(level); ++ty)
      for (int tx = 0; tx < b.memory->tilesX(level); ++tx)
        worst = std::max(worst, measuredError(h, 0, 0, truth, b.memory->tileWindow(level, tx, ty)));
    return worst;
  };
  const auto rung = std::find(kPlanDirections.begin(), kPlanDirections.end(), levelDirections);
  ASSERT_NE(rung, kPlanDirections.end());
  ASSERT_NE(rung, kPlanDirections.begin());
  const double chosen = levelError(levelDirections), cheaper = levelError(*(rung - 1));
  std::printf("  windowed plans: worst tile %.3f deg; level in memory, %d directions: worst tile "
              "%.3f deg, %d directions %.3f deg\n",
              worstWindowed, levelDirections, chosen, *(rung - 1), cheaper);
  EXPECT_LE(chosen, tolerance);
  EXPECT_GT(cheaper, tolerance / 2);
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
  const auto whole = b.memoryCache.get(*b.memory, level, 1, 1, PlannedDirections{levelDirections});
  EXPECT_EQ(whole.geometry->directions, levelDirections);
  EXPECT_EQ(whole.geometry->width, b.memory->shape(level).width);
  const TilePlan w = b.windowedCache.plan(*b.windowed, level, 1, 1, tolerance);
  const auto tile = b.windowedCache.get(*b.windowed, level, 1, 1,
                                              PlannedDirections{w.directions, w.far_field});
  EXPECT_EQ(tile.geometry->directions, w.directions);
  EXPECT_LE(tile.geometry->width, 64 + 1 + 2 * GeometryCache::tileMargin());
}

}  // namespace
}  // namespace terralux::service
