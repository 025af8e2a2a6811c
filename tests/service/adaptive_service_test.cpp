// Adaptive quality through the service: a request with a horizon tolerance gets tiles planned
// one by one, each saying what was chosen, close to the fixed configuration's lighting; a
// flat terrain gets no horizon work and the same lighting.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <set>

#include "client.h"
#include "test_server.h"

namespace terralux::service {
namespace {

std::map<std::pair<int, int>, v1::LightmapTile> region(TestServer& s, double tolerance,
                                                       grpc::Status* status = nullptr,
                                                       double sunAzimuthDeg = 250,
                                                       double interreflectionTolerance = 0) {
  client::Client c(s.target());
  v1::StreamLightmapsRequest r;
  r.set_terrain("demo");
  r.set_x1(s.terrain().tilesX(0) - 1);
  r.set_y1(s.terrain().tilesY(0) - 1);
  r.mutable_lighting()->mutable_sun()->set_azimuth_deg(sunAzimuthDeg);
  r.mutable_lighting()->mutable_sun()->set_elevation_deg(40);  // a grazing sun would flip shadows on 0.1 degree
  r.mutable_lighting()->set_encoding(v1::ENCODING_RGB_FLOAT);
  r.mutable_lighting()->set_horizon_tolerance_deg(tolerance);
  r.mutable_lighting()->set_interreflection_tolerance(interreflectionTolerance);
  std::map<std::pair<int, int>, v1::LightmapTile> out;
  const grpc::Status st = c.streamLightmaps(
      r, [&](const v1::LightmapTile& t) { out[{t.tile().x(), t.tile().y()}] = t; });
  if (status) *status = st;
  return out;
}

// Relative RMS difference of two float RGB tiles.
double relativeRms(const v1::LightmapTile& a, const v1::LightmapTile& b) {
  const std::size_t n = a.data().size() / sizeof(float);
  const auto* x = reinterpret_cast<const float*>(a.data().data());
  const auto* y = reinterpret_cast<const float*>(b.data().data());
  double d = 0, ref = 0;
  for (std::size_t i = 0; i < n; ++i) {
    d += (x[i] - y[i]) * (x[i] - y[i]);
    ref += y[i] * y[i];
  }
  return std::sqrt(d / ref);
}

// Against lightmaps from 128 directions, a tolerance of 1 degree lights at least about as
// well as the fixed 16 directions. In memory every tile of the level gets one count (they
// share a whole-level sweep) and keeps the whole level's exact horizons (no far field cut). Averaged over sun
// azimuths: a shadow's error depends on where the sun falls between two directions.
TEST(AdaptiveService, TilesSayWhatWasChosenAndLightAsWellAsTheFixedConfiguration) {
  TestServer s;
  TestServer fine(2, {}, nullptr, testTerrain(200, 64, 128));
  const std::set<int> choices(kPlanDirections.begin(), kPlanDirections.end());
  const double azimuths[] = {200, 230, 250, 280, 310};
  double adaptiveError = 0, fixedError = 0;
  std::map<int, int> chosen;
  int farSkipped = 0;
  for (const double azimuth : azimuths) {
    const auto fixed = region(s, 0, nullptr, azimuth);
    const auto adaptive = region(s, 1.0, nullptr, azimuth);
    const auto truth = region(fine, 0, nullptr, azimuth);
    ASSERT_EQ(fixed.size(), 16u);
    ASSERT_EQ(adaptive.size(), 16u);
    for (const auto& [key, tile] : adaptive) {
      EXPECT_FALSE(fixed.at(key).quality().adaptive());
      EXPECT_EQ(fixed.at(key).quality().directions(), 16);
      const v1::TileQuality& q = tile.quality();
      EXPECT_TRUE(q.adaptive());
      EXPECT_FALSE(q.horizons_skipped());  // 2.2 km of relief: no tile is flat
      EXPECT_TRUE(choices.count(q.directions())) << q.directions();
      EXPECT_GT(q.estimate_deg(), 0);
      EXPECT_LT(q.estimate_deg(), 1.0);
      if (azimuth == azimuths[0]) {
        ++chosen[q.directions()];
        farSkipped += q.far_field_skipped();
      }
      adaptiveError += relativeRms(tile, truth.at(key)) / (16 * std::size(azimuths));
      fixedError += relativeRms(fixed.at(key), truth.at(key)) / (16 * std::size(azimuths));
    }
  }
  EXPECT_EQ(chosen.size(), 1u);
  EXPECT_EQ(farSkipped, 0);
  std::printf("  directions chosen:");
  for (const auto& [d, n] : chosen) std::printf(" %dx%d", n, d);
  std::printf("; far field skipped on %d of 16; lightmaps against 128 directions: adaptive "
              "%.2f%%, fixed 16 %.2f%% relative RMS (mean over tiles and 5 sun azimuths)\n",
              farSkipped, 100 * adaptiveError, 100 * fixedError);
  EXPECT_LT(adaptiveError, 1.5 * fixedError);
}

TEST(AdaptiveService, AFlatTerrainGetsNoHorizonWorkAndTheSameLighting) {
  geo::Terrain t;
  t.field = Heightfield(130, 130, 30, 30, std::vector<float>(130 * 130, 250.0f));
  TerrainOptions o;
  o.tile_size = 64;
  TestServer s(2, {}, nullptr, std::make_unique<ServedTerrain>("demo", std::move(t), o));
  const auto fixed = region(s, 0);
  const auto adaptive = region(s, 0.15);
  ASSERT_EQ(adaptive.size(), 9u);
  for (const auto& [key, tile] : adaptive) {
    EXPECT_TRUE(tile.quality().horizons_skipped());
    EXPECT_LT(relativeRms(tile, fixed.at(key)), 1e-6);
  }
}

// Mixed scenes, each tile planned against its unplanned tile: the sea (flat, at 0) beside a
// cliff rising to 300 m, a lake (flat, at 40) ringed by 250 m hills, and a plain below a
// 1500 m mountain. Every flat tile is overlooked by higher ground, so none may be planned flat
// (that would drop the shadows cast on it); only the flat plateau on the mountain's top may.
// Each tile within 2 % relative RMS of the fixed configuration's, the sun in the east at 40 degrees.
TEST(AdaptiveService, FlatTilesBelowHigherGroundKeepTheirHorizons) {
  constexpr int kSide = 193;  // 3 x 3 tiles of 64
  std::vector<float> z(kSide * kSide, 0.0f);
  auto at = [&](int x, int y) -> float& { return z[static_cast<std::size_t>(y) * kSide + x]; };
  for (int y = 0; y < kSide; ++y)
    for (int x = 0; x < kSide; ++x) {
      if (x >= 64 && x < 128 && y < 64) at(x, y) = 300;  // the cliff east of the sea tile (0, 0)
      const double r = std::hypot(x - 160, y - 160);  // a lake at 40 ringed by hills
      if (y >= 128 && x >= 128) at(x, y) = r < 20 ? 40 : static_cast<float>(std::min(250.0, 40 + 8 * (r - 20)));
      const double m = std::hypot(x - 96, y - 96);  // the mountain, a plateau on top
      if (x >= 64 && x < 128 && y >= 64 && y < 128) at(x, y) = static_cast<float>(std::max(0.0, 1500 - 25 * std::max(0.0, m - 6)));
    }
  geo::Terrain t;
  t.field = Heightfield(kSide, kSide, 30, 30, std::move(z));
  TerrainOptions o;
  o.tile_size = 64;
  TestServer s(2, {}, nullptr, std::make_unique<ServedTerrain>("demo", std::move(t), o));
  const auto fixed = region(s, 0, nullptr, 95);
  const auto adaptive = region(s, 0.5, nullptr, 95);
  ASSERT_EQ(adaptive.size(), 9u);
  for (const auto& [key, tile] : adaptive) {
    EXPECT_FALSE(tile.quality().horizons_skipped())
        << "tile " << key.first << "," << key.second << " planned flat under higher ground";
    EXPECT_LT(relativeRms(tile, fixed.at(key)), 0.02) << "tile " << key.first << "," << key.second;
  }
}

// With an interreflection tolerance of 1 %, a terrain of gentle hills (22 m of relief) leaves
// the bounce out of every tile and the mountains (2.2 km) keep it in every tile; each tile
// stays within 1 % of the full one. (Plains beside mountains keep it: they see the slopes.)
TEST(AdaptiveService, InterreflectionIsLeftOutOnlyWhereItChangesLittle) {
  for (const double scale : {0.01, 1.0}) {
    TerrainSpec spec;
    spec.width = spec.height = 200;
    spec.seed = 11;
    const Heightfield f = generateTerrain(spec);
    std::vector<float> heights(f.heights().begin(), f.heights().end());
    for (float& z : heights) z *= static_cast<float>(scale);
    geo::Terrain t;
    t.field = Heightfield(200, 200, f.dx(), f.dy(), std::move(heights));
    TerrainOptions o;
    o.tile_size = 64;
    TestServer s(2, {}, nullptr, std::make_unique<ServedTerrain>("demo", std::move(t), o));
    const auto full = region(s, 0);
    const auto lean = region(s, 0, nullptr, 250, 0.01);
    ASSERT_EQ(lean.size(), 16u);
    double lo = 1, hi = 0;
    for (const auto& [key, tile] : lean) {
      const v1::TileQuality& q = tile.quality();
      EXPECT_FALSE(full.at(key).quality().interreflection_skipped());
      EXPECT_EQ(q.interreflection_skipped(), scale < 1) << q.interreflection_bound();
      EXPECT_GT(q.interreflection_bound(), 0);
      EXPECT_EQ(q.interreflection_skipped(), q.interreflection_bound() <= 0.01);
      const double change = relativeRms(tile, full.at(key));
      EXPECT_LE(change, 0.01);
      if (q.interreflection_skipped()) {
        EXPECT_GT(change, 0);  // it did leave something out
      }
      lo = std::min(lo, q.interreflection_bound());
      hi = std::max(hi, q.interreflection_bound());
    }
    std::printf("  relief x %.2f: interreflection bounds %.1e to %.1e\n", scale, lo, hi);
  }
}

TEST(AdaptiveService, ABadToleranceIsRefused) {
  TestServer s;
  grpc::Status st;
  region(s, -1, &st);
  EXPECT_EQ(st.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  region(s, NAN, &st);
  EXPECT_EQ(st.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  region(s, 0, &st, 250, 1.0);
  EXPECT_EQ(st.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  region(s, 0, &st, 250, -0.1);
  EXPECT_EQ(st.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
}

}  // namespace
}  // namespace terralux::service
