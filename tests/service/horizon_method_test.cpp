// The server's horizon method (--horizon-method): with each exact method the engine offers,
// the service's tiles equal the engine's own lighting from that method's horizons.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "client.h"
#include "engine/horizon.h"
#include "test_server.h"

namespace terralux::service {
namespace {

// Small enough for `reference` (a ray march from every texel over the full distance).
constexpr int kSize = 96, kTile = 32;

TEST(HorizonMethod, TheServerOffersTheExactMethods) {
  const auto exact = exactHorizonMethodNames();
  EXPECT_EQ(exact, (std::vector<std::string>{"reference", "sweep"}));
  for (const auto& name : horizonMethodNames())
    EXPECT_EQ(makeHorizonMethod(name)->exact(),
              std::find(exact.begin(), exact.end(), name) != exact.end());
  // An unknown name is refused with the known ones.
  InlineExecutor ex;
  EXPECT_THROW(GeometryCache(1 << 20, ex, nullptr, "nope"), InvalidInput);
}

// Streams the whole level 0 of `s` and checks that every tile equals, bit for bit, the
// engine's relight of that window of the level's geometry from `method`, and the stitched
// region the whole level lit at once within 1e-5 relative (the tolerances of
// Service.StreamedTilesEqualTheEngine). Returns the stitched region.
std::vector<float> servedEqualsEngine(TestServer& s, const std::string& method) {
  const LightingParams params = protoDefaultLighting(135, 30);
  const int tiles = (kSize - 1 + kTile - 1) / kTile;
  client::Client c(s.target());
  v1::StreamLightmapsRequest req;
  req.set_terrain("demo");
  req.set_x1(tiles - 1);
  req.set_y1(tiles - 1);
  *req.mutable_lighting() = lighting();
  const LightingGeometry g = levelGeometry(s.terrain().heldLevel(0), 16, method);
  client::Mosaic mosaic(kTile, 0, 0, tiles - 1, tiles - 1, kSize, kSize);
  int got = 0;
  const grpc::Status st = c.streamLightmaps(req, [&](const v1::LightmapTile& tile) {
    ++got;
    const int x0 = kTile * tile.tile().x(), y0 = kTile * tile.tile().y();
    const Window w{x0, y0, std::min(kTile + 1, kSize - x0), std::min(kTile + 1, kSize - y0)};
    const auto expected = engineWindow(g, w, params);
    const auto rgb = client::decodeRgb(tile);
    ASSERT_EQ(rgb.size(), expected.size() * 3);
    EXPECT_EQ(std::memcmp(rgb.data(), expected.data(), rgb.size() * 4), 0)
        << "tile " << tile.tile().x() << "," << tile.tile().y();
    mosaic.place(tile);
  });
  EXPECT_TRUE(st.ok()) << st.error_message();
  EXPECT_EQ(got, tiles * tiles);
  InlineExecutor ex;
  const Lightmap whole = relight(g, params, ex);
  std::vector<float> flat;
  for (const Rgb& v : whole.irradiance) flat.insert(flat.end(), {v.r, v.g, v.b});
  EXPECT_LT(worstRelative(flat, mosaic.rgb()), 1e-5);
  return mosaic.rgb();
}

// With each exact method, the service serves the engine's lightmap from that method. The
// methods' horizons differ from each other, so a cache that ignored the method fails here.
TEST(HorizonMethod, EachExactMethodServesTheEnginesLightmap) {
  std::vector<std::vector<float>> byMethod;
  for (const std::string& method : exactHorizonMethodNames()) {
    SCOPED_TRACE(method);
    TestServer s(2, {}, nullptr, testTerrain(kSize, kTile), {}, 64, false, method);
    EXPECT_EQ(s.cache.method().name(), method);
    byMethod.push_back(servedEqualsEngine(s, method));
  }
  // The test means something only if the methods' lightmaps differ.
  ASSERT_EQ(byMethod.size(), 2u);
  EXPECT_GT(worstRelative(byMethod[0], byMethod[1]), 1e-4);
}

// An edit under a method other than sweep (whose cached levels cannot be updated in place)
// still serves the edited terrain's lightmap from that method, not the old one's.
TEST(HorizonMethod, EditsUnderTheReferenceMethodServeTheEditedTerrain) {
  ServiceLimits limits;
  limits.open_mutations = true;
  TestServer s(2, limits, nullptr, testTerrain(kSize, kTile), {}, 64, false, "reference");
  const std::vector<float> before = servedEqualsEngine(s, "reference");  // cached now
  v1::DeformTerrainRequest edit;
  edit.set_terrain("demo");
  edit.set_x0(40);
  edit.set_y0(40);
  edit.set_width(8);
  edit.set_height(8);
  edit.set_mode(v1::DEFORM_MODE_ADD);
  for (int i = 0; i < 64; ++i) edit.add_heights(300);
  v1::TerrainChange change;
  client::Client c(s.target());
  ASSERT_TRUE(c.deformTerrain(edit, change).ok());
  EXPECT_GT(change.invalidated_size(), 0);
  const std::vector<float> after = servedEqualsEngine(s, "reference");
  EXPECT_GT(worstRelative(before, after), 1e-3);  // the edit shows
}

}  // namespace
}  // namespace terralux::service
