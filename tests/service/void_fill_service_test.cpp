// void_fill through the service (terralux.proto's VoidFill): with VOID_FILL_INTERPOLATE a
// terrain's lightmaps, horizons and heights are those of the same DEM filled beforehand with
// gdal_fillnodata.py (same parameters), at every level; the void mask marks exactly the DEM's
// voids; without it voids stay NaN. The filled DEM is GDAL's own tool's output, read back
// from its file: an oracle independent of the service's fill.
#include <gdal_priv.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <tuple>
#include <memory>
#include <string>
#include <vector>

#include "client.h"
#include "engine/terrain_generator.h"
#include "geo/raster_io.h"
#include "geo/raster_source.h"
#include "scratch_dir.h"
#include "test_rasters.h"
#include "test_server.h"

namespace terralux::service {
namespace void_fill_service_test {

namespace fs = std::filesystem;
constexpr int kSide = 160, kTile = 32;

std::vector<float> holedHeights() {
  TerrainSpec spec;
  spec.width = spec.height = kSide;
  spec.seed = 29;
  const Heightfield f = generateTerrain(spec);
  std::vector<float> h(f.heights().begin(), f.heights().end());
  for (const auto& [cx, cy, r] : {std::tuple{40, 50, 7}, std::tuple{120, 90, 12}, std::tuple{3, 150, 5}})
    for (int y = std::max(0, cy - r); y <= std::min(kSide - 1, cy + r); ++y)
      for (int x = std::max(0, cx - r); x <= std::min(kSide - 1, cx + r); ++x)
        if ((x - cx) * (x - cx) + (y - cy) * (y - cy) <= r * r) h[std::size_t(y) * kSide + x] = NAN;
  return h;
}

struct Rasters {
  fs::path holed, filled;
};

// The DEM with holes, and gdal_fillnodata.py's fill of it (-md 100, -si 0).
const Rasters& rasters() {
  static const Rasters r = [] {
    const fs::path dir = test::scratchDir("terralux-void-fill-service-");
    Rasters out{dir / "holed.tif", dir / "filled.tif"};
    test::writeRaster(out.holed, kSide, kSide, holedHeights(), {0, 30, 0, 0, 0, -30}, 0);
    fs::remove(out.filled);
    const std::string cmd = "gdal_fillnodata.py -q -md 100 -si 0 " + out.holed.string() + " " +
                            out.filled.string();
    if (std::system(cmd.c_str()) != 0) ADD_FAILURE() << cmd;
    return out;
  }();
  return r;
}

std::unique_ptr<ServedTerrain> servedFrom(const fs::path& path, bool windowed = false) {
  TerrainOptions o;
  o.tile_size = kTile;
  o.apron = 24;
  if (!windowed) return std::make_unique<ServedTerrain>("demo", geo::readTerrain(path.string()), o);
  o.coarse_bytes = 4096;
  return std::make_unique<ServedTerrain>(
      "demo", std::make_shared<const geo::RasterSource>(path.string()), o);
}

v1::VoidFill interpolate(double distance = 0) {
  v1::VoidFill f;
  f.set_mode(v1::VOID_FILL_INTERPOLATE);
  f.set_max_distance(distance);
  return f;
}

v1::GetLightmapRequest lightmapRequest(int level, int x, int y, bool fill) {
  v1::GetLightmapRequest r;
  r.set_terrain("demo");
  r.mutable_tile()->set_level(level);
  r.mutable_tile()->set_x(x);
  r.mutable_tile()->set_y(y);
  *r.mutable_lighting() = lighting(200, 18);
  r.mutable_lighting()->set_encoding(v1::ENCODING_RGB_FLOAT);
  if (fill) *r.mutable_lighting()->mutable_void_fill() = interpolate();
  return r;
}

// Whether sample (c, r) of `level` is a void of the DEM (the base sample under it).
bool voidAt(const std::vector<float>& base, int level, int c, int r) {
  const int bc = std::min(c << level, kSide - 1), br = std::min(r << level, kSide - 1);
  return std::isnan(base[std::size_t(br) * kSide + bc]);
}

TEST(VoidFillService, FilledLightingIsThatOfTheGdalFilledDemAndTheMaskItsVoids) {
  const std::vector<float> base = holedHeights();
  TestServer holed(2, {}, nullptr, servedFrom(rasters().holed));
  TestServer filled(2, {}, nullptr, servedFrom(rasters().filled));
  client::Client ch(holed.target()), cf(filled.target());
  int voids = 0;
  double worst = 0;
  for (int level = 0; level < 3; ++level)
    for (int ty = 0; ty < holed.terrain().tilesY(level); ++ty)
      for (int tx = 0; tx < holed.terrain().tilesX(level); ++tx) {
        SCOPED_TRACE("level " + std::to_string(level) + " tile " + std::to_string(tx) + "," +
                     std::to_string(ty));
        v1::LightmapTile ours, theirs, plain;
        ASSERT_TRUE(ch.getLightmap(lightmapRequest(level, tx, ty, true), ours).ok());
        ASSERT_TRUE(cf.getLightmap(lightmapRequest(level, tx, ty, false), theirs).ok());
        ASSERT_TRUE(ch.getLightmap(lightmapRequest(level, tx, ty, false), plain).ok());
        const auto a = client::decodeRgb(ours), b = client::decodeRgb(theirs),
                   p = client::decodeRgb(plain);
        ASSERT_EQ(a.size(), b.size());
        const Window w = holed.terrain().tileWindow(level, tx, ty);
        const std::size_t n = std::size_t(w.w) * w.h;
        bool anyVoid = false;
        for (std::size_t i = 0; i < n; ++i) {
          const bool v = voidAt(base, level, w.x0 + int(i % w.w), w.y0 + int(i / w.w));
          anyVoid |= v;
          voids += v;
          EXPECT_EQ(std::isnan(p[i * 3]), v) << "the default keeps voids NaN, sample " << i;
          for (int c = 0; c < 3; ++c) {
            ASSERT_TRUE(std::isfinite(a[i * 3 + c])) << i;
            worst = std::max<double>(worst, std::abs(a[i * 3 + c] - b[i * 3 + c]) /
                                        std::max(1.0f, std::abs(b[i * 3 + c])));
          }
        }
        ASSERT_EQ(ours.void_mask().size(), anyVoid ? n : 0);
        for (std::size_t i = 0; i < ours.void_mask().size(); ++i)
          EXPECT_EQ(ours.void_mask()[i] == 1,
                    voidAt(base, level, w.x0 + int(i % w.w), w.y0 + int(i / w.w)))
              << i;
      }
  std::printf("  %d void samples over three levels; worst relative difference %.3g\n", voids,
              worst);
  EXPECT_GT(voids, 400);
  EXPECT_LE(worst, 1e-5);  // the same heights: rounding in the horizons' order of work only
}

TEST(VoidFillService, HeightsAndHorizonsAreTheFilledDemsWithTheMask) {
  const std::vector<float> base = holedHeights();
  TestServer holed(2, {}, nullptr, servedFrom(rasters().holed));
  TestServer filled(2, {}, nullptr, servedFrom(rasters().filled));
  client::Client ch(holed.target()), cf(filled.target());
  for (int level = 0; level < 2; ++level) {
    v1::StreamHorizonTilesRequest sr;
    sr.set_terrain("demo");
    sr.set_with_elevation(true);
    sr.set_half_float(true);
    for (int ty = 0; ty < holed.terrain().tilesY(level); ++ty)
      for (int tx = 0; tx < holed.terrain().tilesX(level); ++tx) {
        v1::TileId* t = sr.add_tiles();
        t->set_level(level);
        t->set_x(tx);
        t->set_y(ty);
      }
    std::map<std::tuple<int, int>, v1::HorizonTile> theirs;
    ASSERT_TRUE(cf.streamHorizonTiles(sr, [&](const v1::HorizonTile& h) {
                    theirs[{h.tile().x(), h.tile().y()}] = h;
                    return true;
                  }).ok());
    *sr.mutable_void_fill() = interpolate(100);
    int seen = 0;
    ASSERT_TRUE(ch.streamHorizonTiles(sr, [&](const v1::HorizonTile& h) {
                    ++seen;
                    const v1::HorizonTile& t = theirs[{h.tile().x(), h.tile().y()}];
                    EXPECT_EQ(h.angles(), t.angles());
                    EXPECT_EQ(h.normals(), t.normals());
                    const auto& e = h.elevation();
                    EXPECT_EQ(e.heights_size(), t.elevation().heights_size());
                    for (int i = 0; i < e.heights_size(); ++i)
                      EXPECT_EQ(e.heights(i), t.elevation().heights(i)) << i;
                    const Window w = holed.terrain().tileWindow(level, h.tile().x(), h.tile().y());
                    bool anyVoid = false;
                    for (int i = 0; i < w.w * w.h; ++i)
                      anyVoid |= voidAt(base, level, w.x0 + i % w.w, w.y0 + i / w.w);
                    EXPECT_EQ(e.void_mask().size(), anyVoid ? std::size_t(w.w * w.h) : 0);
                    for (std::size_t i = 0; i < e.void_mask().size(); ++i)
                      EXPECT_EQ(e.void_mask()[i] == 1,
                                voidAt(base, level, w.x0 + int(i % w.w), w.y0 + int(i / w.w)));
                    return true;
                  }).ok());
    EXPECT_EQ(seen, sr.tiles_size());
  }
  // Without a fill, elevation tiles say NaN at the voids and carry the same mask.
  v1::GetElevationTileRequest er;
  er.set_terrain("demo");
  er.mutable_tile()->set_level(0);
  er.mutable_tile()->set_x(3);
  er.mutable_tile()->set_y(2);  // holds the disc at (120, 90)
  v1::ElevationTile plain, fill;
  ASSERT_TRUE(ch.getElevationTile(er, plain).ok());
  *er.mutable_void_fill() = interpolate();
  ASSERT_TRUE(ch.getElevationTile(er, fill).ok());
  ASSERT_EQ(plain.void_mask().size(), std::size_t(plain.heights_size()));
  EXPECT_EQ(plain.void_mask(), fill.void_mask());
  const Window w = holed.terrain().tileWindow(0, 3, 2);
  int masked = 0;
  for (int i = 0; i < plain.heights_size(); ++i) {
    const bool v = plain.void_mask()[i] == 1;
    EXPECT_EQ(v, voidAt(base, 0, w.x0 + i % w.w, w.y0 + i / w.w)) << i;
    masked += v;
    EXPECT_EQ(std::isnan(plain.heights(i)), v);
    EXPECT_TRUE(std::isfinite(fill.heights(i)));
  }
  EXPECT_GT(masked, 300);
}

TEST(VoidFillService, BadFillsAndWindowedTerrainsAreRefusedNamingWhy) {
  TestServer holed(2, {}, nullptr, servedFrom(rasters().holed));
  client::Client c(holed.target());
  auto status = [&](const v1::VoidFill& f) {
    v1::GetLightmapRequest r = lightmapRequest(0, 0, 0, false);
    *r.mutable_lighting()->mutable_void_fill() = f;
    v1::LightmapTile t;
    return c.getLightmap(r, t);
  };
  v1::VoidFill f = interpolate(10001);
  grpc::Status s = status(f);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(s.error_message().find("lighting.void_fill.max_distance"), std::string::npos)
      << s.error_message();
  f = interpolate(10000);
  f.set_smoothing_iterations(101);
  s = status(f);
  EXPECT_NE(s.error_message().find("smoothing_iterations"), std::string::npos) << s.error_message();
  f = v1::VoidFill();
  f.set_max_distance(50);  // a distance without INTERPOLATE
  EXPECT_EQ(status(f).error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  f = v1::VoidFill();
  f.set_mode(static_cast<v1::VoidFillMode>(7));
  EXPECT_EQ(status(f).error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_TRUE(status(interpolate(10000)).ok());

  TestServer windowed(2, {}, nullptr, servedFrom(rasters().holed, true));
  client::Client cw(windowed.target());
  v1::LightmapTile t;
  s = cw.getLightmap(lightmapRequest(0, 0, 0, true), t);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::FAILED_PRECONDITION);
  EXPECT_NE(s.error_message().find("windowed"), std::string::npos) << s.error_message();
  v1::TerrainInfo info;
  ASSERT_TRUE(cw.getTerrain("demo", info).ok());
  EXPECT_FALSE(info.fills_voids());
  ASSERT_TRUE(c.getTerrain("demo", info).ok());
  EXPECT_TRUE(info.fills_voids());
}

TEST(VoidFillService, AnEditReachesTheFilledTerrain) {
  // The disc at (120, 90) of radius 12: its middle set to 3000 m, which no fill of the ground
  // around gives, so the filled heights around it must come from the edited terrain.
  ServiceLimits limits;
  limits.open_mutations = true;
  TestServer holed(2, limits, nullptr, servedFrom(rasters().holed));
  client::Client c(holed.target());
  v1::GetElevationTileRequest er;
  er.set_terrain("demo");
  er.mutable_tile()->set_level(0);
  er.mutable_tile()->set_x(3);
  er.mutable_tile()->set_y(2);
  *er.mutable_void_fill() = interpolate();
  v1::ElevationTile before, after;
  ASSERT_TRUE(c.getElevationTile(er, before).ok());
  v1::DeformTerrainRequest edit;
  edit.set_terrain("demo");
  edit.set_x0(118);
  edit.set_y0(88);
  edit.set_width(5);
  edit.set_height(5);
  edit.set_mode(v1::DEFORM_MODE_SET);
  edit.add_heights(3000);
  v1::TerrainChange change;
  ASSERT_TRUE(c.deformTerrain(edit, change).ok());
  ASSERT_TRUE(c.getElevationTile(er, after).ok());
  EXPECT_EQ(after.terrain_version(), change.version());
  const Window w = holed.terrain().tileWindow(0, 3, 2);
  const auto at = [&](const v1::ElevationTile& e, int x, int y) {
    return e.heights((y - w.y0) * w.w + x - w.x0);
  };
  EXPECT_LT(at(before, 120, 90), 2900);
  EXPECT_EQ(at(after, 120, 90), 3000);
  // Still-void samples next to the edit are filled from it: higher than before.
  EXPECT_GT(at(after, 120, 85), at(before, 120, 85) + 100);
}

}  // namespace void_fill_service_test
}  // namespace terralux::service
