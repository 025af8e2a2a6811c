// Where a terrain is served from (terrain_loads.h): in memory, or windowed when its heights
// are over --in-memory-mb or its whole-level horizons would take over half of the machine's
// memory; either way the same terrain.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <vector>

#include "scratch_dir.h"
#include "service/terrain_loads.h"
#include "service/tile_geometry.h"
#include "test_rasters.h"

namespace terralux::service {
namespace {

// A 96 x 80 GeoTIFF of 30 m cells: 7680 heights.
std::string raster() {
  const auto p = terralux::test::scratchDir("terralux-loads-test-") / "dem.tif";
  std::vector<float> z(96 * 80);
  for (std::size_t i = 0; i < z.size(); ++i) z[i] = static_cast<float>(i % 97);
  terralux::test::writeRaster(p, 96, 80, z, {0, 30, 0, 0, 0, -30}, 0);
  return p.string();
}

TEST(TerrainLoads, WindowedPastHalfOfMemoryForItsHorizonsOrPastTheInMemoryHeights) {
  const std::string path = raster();
  LoadOptions o;
  const std::size_t horizons = footprint(96 * 80, o.terrain.directions);
  o.memory_bytes = 2 * horizons;  // exactly half: held in memory
  EXPECT_FALSE(loadTerrain("a", path, o)->windowed());
  o.memory_bytes = 2 * horizons - 2;  // just over half
  EXPECT_TRUE(loadTerrain("b", path, o)->windowed());
  o.memory_bytes = 0;  // the machine's: far more than this needs
  EXPECT_FALSE(loadTerrain("c", path, o)->windowed());
  o.in_memory_bytes = 96 * 80 * sizeof(float);  // exactly its heights: in memory
  EXPECT_FALSE(loadTerrain("d", path, o)->windowed());
  o.in_memory_bytes -= 1;
  EXPECT_TRUE(loadTerrain("e", path, o)->windowed());
}

// The pyramid of an odd-sized raster (LevelTiling in the proto): level L has
// ceil(n / 2^L) samples a side and max(1, ceil((samples - 1) / tile)) tiles, down to the
// first level of at most one tile; the same held in memory and windowed.
TEST(TerrainLoads, AnOddSizedRastersLevelsAreTheDocumentedShapesEitherWay) {
  const auto p = terralux::test::scratchDir("terralux-loads-test-") / "odd.tif";
  std::vector<float> z(201 * 150, 10.f);
  terralux::test::writeRaster(p, 201, 150, z, {0, 30, 0, 0, 0, -30}, 0);
  LoadOptions o;
  o.terrain.tile_size = 32;
  const auto held = loadTerrain("held", p.string(), o);
  o.in_memory_bytes = 0;
  const auto windowed = loadTerrain("windowed", p.string(), o);
  ASSERT_FALSE(held->windowed());
  ASSERT_TRUE(windowed->windowed());
  // 201 x 150, 101 x 75, 51 x 38, 26 x 19: the last is within one tile of 32.
  const int widths[] = {201, 101, 51, 26}, heights[] = {150, 75, 38, 19};
  for (const ServedTerrain* t : {held.get(), windowed.get()}) {
    ASSERT_EQ(t->levels(), 4) << t->name();
    for (int level = 0; level < 4; ++level) {
      EXPECT_EQ(t->shape(level).width, widths[level]) << t->name() << " level " << level;
      EXPECT_EQ(t->shape(level).height, heights[level]) << t->name() << " level " << level;
      EXPECT_EQ(t->tilesX(level), std::max(1, (widths[level] - 1 + 31) / 32)) << t->name();
      EXPECT_EQ(t->tilesY(level), std::max(1, (heights[level] - 1 + 31) / 32)) << t->name();
      EXPECT_DOUBLE_EQ(t->shape(level).dx, 30.0 * (1 << level)) << t->name();
    }
  }
}

}  // namespace
}  // namespace terralux::service
