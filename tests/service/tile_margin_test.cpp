// The margin a per-tile geometry keeps around its tile is what lighting the tile reads past
// it (relightApron) for the lighting requests get, not a constant that must match one.
#include <gtest/gtest.h>

#include "engine/window_lighting.h"
#include "service/request_translation.h"
#include "test_server.h"

namespace terralux::service {
namespace {

TEST(TileMargin, IsTheApronOfTheLightingRequestsGet) {
  const int margin = GeometryCache::tileMargin();
  EXPECT_EQ(margin, relightApron(lightingFromRequest(lighting())));
  v1::LightingParameters hood = lighting();
  hood.set_interreflection(v1::INTERREFLECTION_NEIGHBOURHOOD);
  EXPECT_EQ(margin, relightApron(lightingFromRequest(hood)));
  EXPECT_GT(margin, 0);
}

// A per-tile geometry (here a flat tile's, which in-memory terrains keep per tile) covers its
// tile and exactly the margin on every side inside the level, clipped at its edges.
TEST(TileMargin, ATilesGeometryReachesTheMarginPastIt) {
  const auto terrain = testTerrain();  // 200 x 200, tiles of 64
  ThreadPool pool(2);
  GeometryCache cache(64u << 20, pool);
  const int m = GeometryCache::tileMargin();
  const auto inner = cache.get(*terrain, 0, 1, 1, FlatTile{});
  EXPECT_EQ(inner.x0, 64 - m);
  EXPECT_EQ(inner.y0, 64 - m);
  EXPECT_EQ(inner.geometry->width, 65 + 2 * m);
  EXPECT_EQ(inner.geometry->height, 65 + 2 * m);
  const auto corner = cache.get(*terrain, 0, 0, 0, FlatTile{});
  EXPECT_EQ(corner.x0, 0);
  EXPECT_EQ(corner.geometry->width, 65 + m);
}

}  // namespace
}  // namespace terralux::service
