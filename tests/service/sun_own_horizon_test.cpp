// lighting.sun_horizon: the service lights a tile with the horizon swept at the sun's own
// azimuth (LightingParams::sun_horizon; the default) or one interpolated between its
// directions (SUN_HORIZON_INTERPOLATED).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <map>

#include "client.h"
#include "engine/terrain_edit.h"
#include "engine/window_lighting.h"
#include "service/tile_compute.h"
#include "both_ways.h"
#include "test_server.h"

namespace terralux::service {
namespace {

// A low sun between two of the 16 directions (78.75 is halfway from 67.5 to 90).
constexpr double kSunAzimuth = 78.75, kSunElevation = 6;

// In memory: every streamed tile equals, bit for bit, the engine's relight of that window of
// the level with the sweep's horizon along the sun's azimuth over the whole level, and says
// so in its quality, whether OWN is asked for or nothing is; INTERPOLATED's tiles are the
// engine's interpolated relight and differ (so the scene tests it).
TEST(SunOwnHorizon, InMemoryTilesAreTheEnginesWithTheSunsOwnHorizon) {
  TestServer s(2, {}, nullptr, testTerrain(128, 64));
  const Heightfield& level = s.terrain().heldLevel(0);
  const LightingGeometry g = levelGeometry(level);
  InlineExecutor ex;
  LightingParams p = protoDefaultLighting(kSunAzimuth, kSunElevation);
  HorizonOptions o;
  const std::vector<float> own =
      makeHorizonMethod("sweep")->computeAlong(level, o, p.sun_azimuth, ex);
  client::Client c(s.target());
  double moved = 0;
  // Unset is the default: the sun's own horizon.
  for (const v1::SunHorizon kind :
       {v1::SUN_HORIZON_UNSPECIFIED, v1::SUN_HORIZON_OWN, v1::SUN_HORIZON_INTERPOLATED}) {
    const bool ownSun = kind != v1::SUN_HORIZON_INTERPOLATED;
    v1::StreamLightmapsRequest req;
    req.set_terrain("demo");
    req.set_x1(1);
    req.set_y1(1);
    *req.mutable_lighting() = lighting(kSunAzimuth, kSunElevation);
    if (kind != v1::SUN_HORIZON_UNSPECIFIED) req.mutable_lighting()->set_sun_horizon(kind);
    p.sun_horizon = ownSun ? std::span<const float>(own) : std::span<const float>();
    int got = 0;
    const grpc::Status st = c.streamLightmaps(req, [&](const v1::LightmapTile& tile) {
      ++got;
      EXPECT_EQ(tile.quality().sun_own_horizon(), ownSun);
      const Window w = s.terrain().tileWindow(0, tile.tile().x(), tile.tile().y());
      const Lightmap expected = relightWindow(g, {w.x0, w.y0, w.x0 + w.w, w.y0 + w.h}, p);
      const auto rgb = client::decodeRgb(tile);
      ASSERT_EQ(rgb.size(), expected.irradiance.size() * 3);
      EXPECT_EQ(std::memcmp(rgb.data(), expected.irradiance.data(), rgb.size() * 4), 0)
          << "tile " << tile.tile().x() << "," << tile.tile().y() << (ownSun ? ", own" : "");
      if (!ownSun) {
        LightingParams q = p;
        q.sun_horizon = own;
        const Lightmap withOwn = relightWindow(g, {w.x0, w.y0, w.x0 + w.w, w.y0 + w.h}, q);
        std::vector<float> a(rgb.begin(), rgb.end()), b;
        for (const Rgb& v : withOwn.irradiance) b.insert(b.end(), {v.r, v.g, v.b});
        moved = std::max(moved, worstRelative(a, b));
      }
    });
    EXPECT_TRUE(st.ok()) << st.error_message();
    EXPECT_EQ(got, 4);
  }
  EXPECT_GT(moved, 0.1) << "the sun's own horizon changes nothing here: the scene tests nothing";
}

// A value the service does not know is refused, not read as either.
TEST(SunOwnHorizon, AnUnknownSunHorizonIsRefused) {
  TestServer s(1, {}, nullptr, testTerrain(64, 64));
  client::Client c(s.target());
  v1::StreamLightmapsRequest req;
  req.set_terrain("demo");
  *req.mutable_lighting() = lighting(kSunAzimuth, kSunElevation);
  req.mutable_lighting()->set_sun_horizon(static_cast<v1::SunHorizon>(7));
  const grpc::Status st = c.streamLightmaps(req, [](const v1::LightmapTile&) {});
  EXPECT_EQ(st.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(st.error_message().find("sun_horizon"), std::string::npos) << st.error_message();
}

// Level 0's tiles with the sun's own horizon, as float RGB per tile (x, y).
std::map<std::pair<int, int>, std::string> ownSunTiles(TestServer& s) {
  client::Client c(s.target());
  v1::StreamLightmapsRequest req;
  req.set_terrain("demo");
  req.set_x1(1);
  req.set_y1(1);
  *req.mutable_lighting() = lighting(kSunAzimuth, kSunElevation);
  req.mutable_lighting()->set_sun_horizon(v1::SUN_HORIZON_OWN);
  std::map<std::pair<int, int>, std::string> out;
  EXPECT_TRUE(c.streamLightmaps(req, [&](const v1::LightmapTile& tile) {
                 out[{tile.tile().x(), tile.tile().y()}] = tile.data();
               }).ok());
  return out;
}

// After an edit the same sun position sweeps the edited level: the tiles equal a server's
// started on the edited terrain, not the planes cached before the edit (a 400 m block east of
// tile (0, 0), in the sun's way).
TEST(SunOwnHorizon, AnEditIsSweptAgain) {
  ServiceLimits open;
  open.open_mutations = true;
  TestServer s(2, open, nullptr, testTerrain(128, 64));
  const auto before = ownSunTiles(s);
  v1::DeformTerrainRequest d;
  d.set_terrain("demo");
  d.set_x0(80);
  d.set_y0(20);
  d.set_width(6);
  d.set_height(30);
  d.set_mode(v1::DEFORM_MODE_ADD);
  for (int i = 0; i < 6 * 30; ++i) d.add_heights(400);
  client::Client c(s.target());
  v1::TerrainChange change;
  ASSERT_TRUE(c.deformTerrain(d, change).ok());
  const auto after = ownSunTiles(s);

  HeightEdit e;
  e.rect = {80, 20, 86, 50};
  e.mode = EditMode::kAdd;
  e.values.assign(d.heights().begin(), d.heights().end());
  geo::Terrain edited;
  const auto original = testTerrain(128, 64);
  edited.field = applyEdit(original->heldLevel(0), e);
  TestServer fresh(2, {}, nullptr,
                   std::make_unique<ServedTerrain>("demo", std::move(edited), original->options()));
  const auto expected = ownSunTiles(fresh);
  ASSERT_EQ(after.size(), 4u);
  for (const auto& [tile, data] : after) {
    EXPECT_EQ(data, expected.at(tile)) << "tile " << tile.first << "," << tile.second;
  }
  EXPECT_NE(before.at({0, 0}), after.at({0, 0})) << "the edit does not reach tile (0, 0)";
}

// Windowed (tiles read from the raster, the far field from coarse levels): each tile's own
// horizon comes from its window and far field, four directions turned onto the sun. Against
// the same raster in memory with the sun's own horizon, its lightmaps are closer than the
// windowed tiles lit with the interpolated horizon are. A wall 1500 m high and 32 columns
// wide along the east edge, 6 to 8 km from the western tiles (past their windows, 10 to 14
// degrees up), shades them from the sun at 6 degrees only through the far field.
TEST(SunOwnHorizon, WindowedTilesSweepTheirOwnWindowAndFarField) {
  TerrainSpec spec;
  spec.width = spec.height = 300;
  spec.seed = 3;
  Heightfield f = generateTerrain(spec);
  for (int r = 0; r < f.height(); ++r)
    for (int c = 264; c < 296; ++c) f.set(c, r, f.at(c, r) + 1500);
  BothWays b(f);
  const ServedTerrain &memory = *b.memory, &windowed = *b.windowed;
  GeometryCache &memoryCache = b.memoryCache, &windowedCache = b.windowedCache;
  ASSERT_TRUE(windowed.windowed());
  TileRequest request;
  request.lighting = protoDefaultLighting(kSunAzimuth, kSunElevation);
  request.encoding = TileEncoding::kRgbFloat;
  double sqOwn = 0, sqInterpolated = 0, sqBoth = 0, ref = 0, refBoth = 0;
  for (int ty = 0; ty < memory.tilesY(0); ++ty)
    for (int tx = 0; tx < memory.tilesX(0); ++tx) {
      const TileJob job = jobFor(memory, {0, tx, ty}, 0, kSunAzimuth, kSunElevation, "");
      auto lit = [&](const ServedTerrain& t, GeometryCache& cache, bool ownSun) {
        TileRequest r = request;
        r.sun_own_horizon = ownSun;
        v1::LightmapTile out;
        computeTile(t, cache, r, job, "test", out);
        EXPECT_EQ(out.quality().sun_own_horizon(), ownSun);
        return client::decodeRgb(out);
      };
      const auto truth = lit(memory, memoryCache, true);
      const auto own = lit(windowed, windowedCache, true);
      const auto interpolated = lit(windowed, windowedCache, false);
      const auto memoryInterpolated = lit(memory, memoryCache, false);
      for (std::size_t i = 0; i < truth.size(); ++i) {
        sqOwn += std::pow(own[i] - truth[i], 2);
        sqInterpolated += std::pow(interpolated[i] - truth[i], 2);
        ref += std::pow(truth[i], 2);
        sqBoth += std::pow(interpolated[i] - memoryInterpolated[i], 2);
        refBoth += std::pow(memoryInterpolated[i], 2);
      }
    }
  const double own = std::sqrt(sqOwn / ref), interpolated = std::sqrt(sqInterpolated / ref);
  const double both = std::sqrt(sqBoth / refBoth);
  std::printf("windowed against in memory, relative RMS: both with the sun's own horizon %.4f,"
              " both interpolated %.4f; windowed interpolated against in memory own %.4f\n",
              own, both, interpolated);
  EXPECT_LT(own, 1.5 * both);  // the windowed own horizon is as close as the windowed blend
  EXPECT_LT(own, 0.5 * interpolated);
}

}  // namespace
}  // namespace terralux::service
