// A raster stored south up (a positive y pixel size) or east to west, served: every tile,
// in memory and windowed, is the tile of the north-up file of the same ground, and the
// terrain says the same geotransform and convergence. Read as it lay, a south-up raster was
// mirrored: a lightmap with the sun at 90 degrees was 86 % relative RMS off.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <memory>
#include <string>

#include "client.h"
#include "engine/terrain_generator.h"
#include "geo/raster_io.h"
#include "geo/raster_source.h"
#include "scratch_dir.h"
#include "test_rasters.h"
#include "test_server.h"

namespace terralux::service {
namespace {

namespace fs = std::filesystem;
using test::RasterOrder;

fs::path writeDem(RasterOrder order, const std::string& name) {
  TerrainSpec spec;
  spec.width = 150;
  spec.height = 130;
  spec.seed = 21;
  const Heightfield f = generateTerrain(spec);
  std::vector<float> h(f.heights().begin(), f.heights().end());
  for (int i = 0; i < 50; ++i) h[static_cast<std::size_t>(i * 31 % 130) * 150 + i * 17 % 150] = NAN;
  const fs::path p = test::scratchDir("terralux-georef-tile-test-") / (name + ".tif");
  // UTM 11N near the zone's edge, 64 N: grid north 2.8 degrees off true north.
  test::writeRaster(p, 150, 130, h, {230000, 30, 0, 7100000, 0, -30}, 32611, order);
  return p;
}

std::unique_ptr<ServedTerrain> served(const fs::path& path, bool windowed) {
  TerrainOptions options;
  options.tile_size = 64;
  options.apron = 24;
  if (windowed) {
    options.coarse_bytes = 4096;  // level 0 and 1 read a window at a time
    return std::make_unique<ServedTerrain>(
        "demo", std::make_shared<const geo::RasterSource>(path.string()), options);
  }
  return std::make_unique<ServedTerrain>("demo", geo::readTerrain(path.string()), options);
}

TEST(GeorefTiles, SouthUpAndEastToWestRastersServeTheNorthUpGroundsTiles) {
  const fs::path north = writeDem(RasterOrder::kNorthUp, "north");
  for (const auto& [order, name] : {std::pair{RasterOrder::kSouthUp, std::string("south-up")},
                                    std::pair{RasterOrder::kEastToWest, std::string("east-to-west")}}) {
    const fs::path other = writeDem(order, name);
    for (const bool windowed : {false, true}) {
      TestServer a(2, {}, nullptr, served(north, windowed)), b(2, {}, nullptr, served(other, windowed));
      const std::string what = name + (windowed ? ", windowed" : ", in memory");
      ASSERT_EQ(a.terrain().windowed(), windowed);
      client::Client ca(a.target()), cb(b.target());
      v1::TerrainInfo ia, ib;
      ASSERT_TRUE(ca.getTerrain("demo", ia).ok());
      ASSERT_TRUE(cb.getTerrain("demo", ib).ok());
      EXPECT_EQ(ia.SerializeAsString(), ib.SerializeAsString()) << what;
      EXPECT_LT(ia.convergence_deg(), -1.0) << "the scene should test true azimuths";
      for (int level = 0; level < 2; ++level)
        for (int ty = 0; ty < a.terrain().tilesY(level); ++ty)
          for (int tx = 0; tx < a.terrain().tilesX(level); ++tx) {
            v1::GetLightmapRequest r;
            r.set_terrain("demo");
            r.mutable_tile()->set_level(level);
            r.mutable_tile()->set_x(tx);
            r.mutable_tile()->set_y(ty);
            *r.mutable_lighting() = lighting(90, 12);  // a low sun from the east
            v1::LightmapTile ta, tb;
            ASSERT_TRUE(ca.getLightmap(r, ta).ok());
            ASSERT_TRUE(cb.getLightmap(r, tb).ok());
            EXPECT_EQ(ta.data(), tb.data()) << what << ", level " << level << " tile " << tx
                                            << "," << ty;
          }
    }
  }
}

}  // namespace
}  // namespace terralux::service
