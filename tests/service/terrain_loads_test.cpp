// Where a terrain is served from (terrain_loads.h): in memory, or windowed when its heights
// are over --in-memory-mb or its whole-level horizons would take over half of the machine's
// memory; either way the same terrain.
#include <gtest/gtest.h>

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

}  // namespace
}  // namespace terralux::service
