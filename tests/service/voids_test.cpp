// Voids through every path of the service (docs/design.md: "Voids stay nodata in every output;
// they never spread NaN into their neighbours"): a terrain with discs and single samples of
// nodata, served in memory and windowed, at three levels. A level's sample is a void exactly
// where the finer level's sample under it is (the pyramid keeps sample positions, so the base
// sample (c 2^L, r 2^L)); every lightmap and elevation tile is NaN exactly there.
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

constexpr int kSide = 200, kTile = 32;

std::vector<float> voidedHeights() {
  TerrainSpec spec;
  spec.width = spec.height = kSide;
  spec.seed = 17;
  const Heightfield f = generateTerrain(spec);
  std::vector<float> h(f.heights().begin(), f.heights().end());
  for (const auto& [cx, cy, r] : {std::tuple{40, 50, 6}, std::tuple{130, 90, 9}, std::tuple{96, 160, 3}})
    for (int y = cy - r; y <= cy + r; ++y)
      for (int x = cx - r; x <= cx + r; ++x)
        if ((x - cx) * (x - cx) + (y - cy) * (y - cy) <= r * r) h[std::size_t(y) * kSide + x] = NAN;
  for (int i = 0; i < 30; ++i) h[std::size_t(i * 37 % kSide) * kSide + i * 53 % kSide] = NAN;
  return h;
}

// Whether sample (c, r) of `level` is a void: the base sample under it, from the heights the
// test wrote (not from the server's pyramid).
bool voidAt(const std::vector<float>& base, int level, int c, int r) {
  const int bc = std::min(c << level, kSide - 1), br = std::min(r << level, kSide - 1);
  return std::isnan(base[std::size_t(br) * kSide + bc]);
}

std::unique_ptr<ServedTerrain> servedWithVoids(const std::filesystem::path& path, bool windowed) {
  TerrainOptions o;
  o.tile_size = kTile;
  o.apron = 24;
  if (!windowed) return std::make_unique<ServedTerrain>("demo", geo::readTerrain(path.string()), o);
  o.coarse_bytes = 4096;  // levels 0 and 1 read from the raster a window at a time
  return std::make_unique<ServedTerrain>(
      "demo", std::make_shared<const geo::RasterSource>(path.string()), o);
}

TEST(Voids, EveryTileOfEveryLevelIsNanExactlyAtTheVoids) {
  const std::vector<float> base = voidedHeights();
  const auto path = test::scratchDir("terralux-voids-test-") / "voided.tif";
  test::writeRaster(path, kSide, kSide, base, {0, 30, 0, 0, 0, -30}, 0);
  for (const bool windowed : {false, true}) {
    TestServer s(2, {}, nullptr, servedWithVoids(path, windowed));
    ASSERT_EQ(s.terrain().windowed(), windowed);
    client::Client c(s.target());
    int voids = 0, texels = 0;
    for (int level = 0; level < 3; ++level)
      for (int ty = 0; ty < s.terrain().tilesY(level); ++ty)
        for (int tx = 0; tx < s.terrain().tilesX(level); ++tx) {
          const Window w = s.terrain().tileWindow(level, tx, ty);
          v1::GetLightmapRequest r;
          r.set_terrain("demo");
          r.mutable_tile()->set_level(level);
          r.mutable_tile()->set_x(tx);
          r.mutable_tile()->set_y(ty);
          *r.mutable_lighting() = lighting(135, 25);
          v1::LightmapTile tile;
          ASSERT_TRUE(c.getLightmap(r, tile).ok());
          const std::vector<float> rgb = client::decodeRgb(tile);
          v1::GetElevationTileRequest er;
          er.set_terrain("demo");
          *er.mutable_tile() = r.tile();
          v1::ElevationTile e;
          ASSERT_TRUE(c.getElevationTile(er, e).ok());
          ASSERT_EQ(e.heights_size(), w.w * w.h);
          for (int y = 0; y < w.h; ++y)
            for (int x = 0; x < w.w; ++x) {
              const std::size_t i = std::size_t(y) * w.w + x;
              const bool v = voidAt(base, level, w.x0 + x, w.y0 + y);
              voids += v;
              ++texels;
              ASSERT_EQ(std::isnan(rgb[i * 3]), v)
                  << (windowed ? "windowed" : "in memory") << ", level " << level << ", sample ("
                  << w.x0 + x << ", " << w.y0 + y << "): " << rgb[i * 3];
              ASSERT_EQ(std::isnan(e.heights(static_cast<int>(i))), v) << "elevation, level " << level;
            }
        }
    std::printf("  %s: %d of %d samples void over three levels\n",
                windowed ? "windowed" : "in memory", voids, texels);
    EXPECT_GT(voids, 300);
  }
}

}  // namespace
}  // namespace terralux::service
