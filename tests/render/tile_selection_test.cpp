// The viewer's choice of tiles (tile_streamer.h): a quadtree over the server's pyramid,
// refined where a tile is nearer than lod times its size, at most maxTiles, nearest first,
// its leaves covering the terrain once.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "tile_streamer.h"

namespace terralux::render {
namespace {

// 1025 x 1025 samples of 30 m, tiles of 64: 16 x 16 tiles at level 0, one at level 4.
v1::TerrainInfo terrain() {
  v1::TerrainInfo t;
  t.set_width(1025);
  t.set_height(1025);
  t.set_cell_size_x(30);
  t.set_cell_size_y(30);
  t.set_tile_size(64);
  t.set_levels(5);
  t.set_min_height(0);
  t.set_max_height(1000);
  for (int level = 0, n = 16; level < 5; ++level, n /= 2) {
    v1::LevelTiling* l = t.add_level_tiling();
    l->set_width((1024 >> level) + 1);
    l->set_height((1024 >> level) + 1);
    l->set_tiles_x(n);
    l->set_tiles_y(n);
  }
  return t;
}

// Distance from the camera to the nearest point of a tile's square at the terrain's middle
// height (written here from the tile's extent: level L tiles are 64 x 30 x 2^L m a side,
// x east from 0, y north, row 0 at the top).
double distanceTo(const FlyCamera& cam, const TileKey& k) {
  const double size = 64 * 30.0 * (1 << k.level), x0 = k.x * size, y1 = -k.y * size;
  const double dx = cam.x - std::clamp(cam.x, x0, x0 + size);
  const double dy = cam.y - std::clamp(cam.y, y1 - size, y1);
  return std::sqrt(dx * dx + dy * dy + (cam.z - 500) * (cam.z - 500));
}

TEST(TileSelection, LeavesCoverTheTerrainOnceNearestFirstWithinTheLimit) {
  const v1::TerrainInfo t = terrain();
  FlyCamera cam;
  cam.x = 300 * 30.0;  // over sample (300, 400): level-0 tile (4, 6)
  cam.y = -400 * 30.0;
  cam.z = 600;
  for (const std::size_t limit : {256u, 40u}) {
    const std::vector<TileKey> tiles = selectTiles(t, cam, 1.5, limit);
    ASSERT_FALSE(tiles.empty());
    EXPECT_LE(tiles.size(), limit);
    // Every level-0 tile under exactly one leaf.
    std::vector<int> covered(16 * 16, 0);
    for (const TileKey& k : tiles) {
      const int n = 1 << k.level;
      for (int y = k.y * n; y < std::min(16, (k.y + 1) * n); ++y)
        for (int x = k.x * n; x < std::min(16, (k.x + 1) * n); ++x) ++covered[y * 16 + x];
    }
    EXPECT_EQ(std::count(covered.begin(), covered.end(), 1), 256) << "limit " << limit;
    // Nearest first; the first is the finest tile under the camera.
    for (std::size_t i = 1; i < tiles.size(); ++i)
      EXPECT_LE(distanceTo(cam, tiles[i - 1]), distanceTo(cam, tiles[i]) + 1e-6) << i;
    EXPECT_EQ(tiles.front(), (TileKey{0, 4, 6})) << "limit " << limit;
    // Refined only where near: a tile is a leaf at level L > 0 only if it is at least lod
    // times its size away, or the limit stopped the refinement.
    // And a leaf below the top level has a parent that was near enough to refine.
    for (const TileKey& k : tiles) {
      if (k.level > 0 && limit == 256u) {
        EXPECT_GE(distanceTo(cam, k), 1.5 * 64 * 30.0 * (1 << k.level)) << k.level;
      }
      if (k.level < 4) {
        const TileKey parent{k.level + 1, k.x / 2, k.y / 2};
        EXPECT_LT(distanceTo(cam, parent), 1.5 * 64 * 30.0 * (1 << parent.level)) << k.level;
      }
    }
  }
}

}  // namespace
}  // namespace terralux::render
