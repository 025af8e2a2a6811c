// DeformTerrain end to end: after a crater, the tiles the server says are invalidated are
// exactly those whose lightmaps changed, every tile equals a server started on the edited
// terrain, watchers hear of it, and the token, version and stream limits hold.
#include <gtest/gtest.h>

#include <shared_mutex>

#include <cmath>
#include <map>
#include <set>
#include <thread>

#include "client.h"
#include "test_server.h"

namespace terralux::service {
namespace {

using TileKey = std::tuple<int, int, int>;  // level, x, y

// Every tile of every level, lit by one sun, as raw float RGB bytes.
// These servers take edits without a token (the token has its own test below).
ServiceLimits openToEdits() {
  ServiceLimits limits;
  limits.open_mutations = true;
  return limits;
}

std::map<TileKey, v1::LightmapTile> allTiles(TestServer& s) {
  client::Client c(s.target());
  std::map<TileKey, v1::LightmapTile> out;
  const ServedTerrain& t = s.terrain();
  for (int level = 0; level < t.levels(); ++level) {
    v1::StreamLightmapsRequest r;
    r.set_terrain("demo");
    r.set_level(level);
    r.set_x1(t.tilesX(level) - 1);
    r.set_y1(t.tilesY(level) - 1);
    r.mutable_lighting()->mutable_sun()->set_azimuth_deg(300);
    r.mutable_lighting()->mutable_sun()->set_elevation_deg(12);
    r.mutable_lighting()->set_encoding(v1::ENCODING_RGB_FLOAT);
    EXPECT_TRUE(c.streamLightmaps(r, [&](const v1::LightmapTile& tile) {
                   out[{tile.tile().level(), tile.tile().x(), tile.tile().y()}] = tile;
                 }).ok());
  }
  return out;
}

// A crater of radius r samples and depth `depth` at (cx, cy), as an ADD edit.
v1::DeformTerrainRequest crater(int cx, int cy, int r, float depth) {
  v1::DeformTerrainRequest d;
  d.set_terrain("demo");
  d.set_x0(cx - r);
  d.set_y0(cy - r);
  d.set_width(2 * r + 1);
  d.set_height(2 * r + 1);
  d.set_mode(v1::DEFORM_MODE_ADD);
  for (int y = -r; y <= r; ++y)
    for (int x = -r; x <= r; ++x) {
      const double q = std::hypot(x, y) / r;
      d.add_heights(q < 1 ? static_cast<float>(-depth * (1 - q * q)) : 0.0f);
    }
  return d;
}

// The demo terrain with the same edit applied before it is served.
std::unique_ptr<ServedTerrain> editedTerrain(int size, int tileSize,
                                             const v1::DeformTerrainRequest& d) {
  const auto original = testTerrain(size, tileSize);
  HeightEdit e;
  e.rect = {d.x0(), d.y0(), d.x0() + d.width(), d.y0() + d.height()};
  e.mode = EditMode::kAdd;
  e.values.assign(d.heights().begin(), d.heights().end());
  geo::Terrain t;
  t.field = applyEdit(original->heldLevel(0), e);
  t.georef = original->georef();
  return std::make_unique<ServedTerrain>("demo", std::move(t), original->options());
}

TEST(Deform, InvalidatesExactlyTheTilesThatChangeAndEqualsAFreshServer) {
  constexpr int kSize = 512, kTile = 64;  // 8 x 8 tiles at level 0, 4 levels
  TestServer s(2, openToEdits(), nullptr, testTerrain(kSize, kTile));
  const auto before = allTiles(s);  // also caches every level's geometry
  client::Client c(s.target());

  // A watcher, subscribed before the edit.
  std::vector<v1::TerrainChange> heard;
  std::thread watcher([&] {
    client::Client w(s.target(), std::chrono::seconds(30));
    v1::WatchTerrainRequest req;
    req.set_terrain("demo");
    w.watchTerrain(req, [&](const v1::TerrainChange& ch) {
      heard.push_back(ch);
      return false;
    });
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(300));

  const auto edit = crater(300, 180, 12, 120);
  v1::TerrainChange change;
  ASSERT_TRUE(c.deformTerrain(edit, change).ok());
  watcher.join();
  EXPECT_EQ(change.version(), 2u);
  EXPECT_NE(change.edit_digest(), 0u);

  const auto after = allTiles(s);
  TestServer fresh(2, openToEdits(), nullptr, editedTerrain(kSize, kTile, edit));
  const auto expected = allTiles(fresh);
  ASSERT_EQ(after.size(), before.size());
  ASSERT_EQ(expected.size(), before.size());

  std::set<TileKey> invalidated, changed;
  for (const auto& t : change.invalidated()) invalidated.insert({t.level(), t.x(), t.y()});
  std::size_t differFromFresh = 0;
  for (const auto& [key, tile] : after) {
    EXPECT_EQ(tile.terrain_version(), 2u);
    differFromFresh += tile.data() != expected.at(key).data();
    if (tile.data() != before.at(key).data()) changed.insert(key);
  }
  EXPECT_EQ(differFromFresh, 0u) << "tiles differ from a server started on the edited terrain";
  EXPECT_EQ(invalidated, changed) << "invalidated tiles must be exactly the changed ones";
  EXPECT_GT(changed.size(), 0u);
  EXPECT_LT(changed.size(), before.size() / 2);
  std::printf("  crater r=12 on %d^2, tiles of %d: %zu of %zu tiles (all levels) invalidated "
              "and changed; %lld texel-directions recomputed; edit took %.3f s\n",
              kSize, kTile, changed.size(), before.size(),
              static_cast<long long>(change.texels_recomputed()), change.seconds());

  ASSERT_EQ(heard.size(), 1u);
  EXPECT_EQ(heard[0].version(), 2u);
  EXPECT_EQ(heard[0].invalidated_size(), change.invalidated_size());

  // A watcher that was at version 1 is replayed the change.
  v1::WatchTerrainRequest since;
  since.set_terrain("demo");
  since.set_since_version(1);
  std::vector<std::uint64_t> replayed;
  ASSERT_TRUE(c.watchTerrain(since, [&](const v1::TerrainChange& ch) {
                 replayed.push_back(ch.version());
                 return false;
               }).ok());
  EXPECT_EQ(replayed, std::vector<std::uint64_t>{2});
}

// An edit on a server that has computed nothing yet (no level cached): the report, bounded
// from the heights alone (texelsSeeing), names every tile whose lightmap the edit changes, at
// every level, and not every tile. A 900 m mound under a sun 12 degrees up casts its shadow
// 4 km, 2 tiles and more from the edit: tiles that only the horizons link to it.
TEST(Deform, AtUncachedLevelsTheReportHoldsEveryTileThatChanges) {
  constexpr int kSize = 512, kTile = 64;
  const auto edit = crater(120, 330, 10, -900);
  TestServer s(2, openToEdits(), nullptr, testTerrain(kSize, kTile));
  client::Client c(s.target());
  v1::TerrainChange change;
  ASSERT_TRUE(c.deformTerrain(edit, change).ok());
  EXPECT_EQ(change.texels_recomputed(), 0) << "nothing was cached to bring up to date";
  std::set<TileKey> invalidated;
  for (const auto& t : change.invalidated()) invalidated.insert({t.level(), t.x(), t.y()});
  TestServer original(2, openToEdits(), nullptr, testTerrain(kSize, kTile));
  const auto before = allTiles(original), after = allTiles(s);
  std::set<TileKey> changed;
  for (const auto& [key, tile] : after)
    if (tile.data() != before.at(key).data()) changed.insert(key);
  std::vector<TileKey> missed;
  for (const TileKey& k : changed)
    if (!invalidated.count(k)) missed.push_back(k);
  for (const auto& [level, x, y] : missed)
    ADD_FAILURE() << "changed but not reported: level " << level << " tile (" << x << ", " << y << ")";
  EXPECT_GT(changed.size(), 0u);
  EXPECT_LT(invalidated.size(), before.size()) << "every tile reported";
  std::printf("  uncached: %zu tiles changed, %zu reported, of %zu\n", changed.size(),
              invalidated.size(), before.size());
}

TEST(Deform, NeedsTheTokenAndTheExpectedVersionAndChangesNothingWithout) {
  ServiceLimits limits;
  limits.auth_token = "s3cret-token-0123456789";
  TestServer s(2, limits);
  client::Client c(s.target());
  const auto before = allTiles(s);
  const auto edit = crater(100, 100, 6, 50);
  v1::TerrainChange change;
  EXPECT_EQ(c.deformTerrain(edit, change).error_code(), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_EQ(c.deformTerrain(edit, change, "wrong-token-0123456789").error_code(),
            grpc::StatusCode::UNAUTHENTICATED);
  auto stale = edit;
  stale.set_expected_version(7);
  EXPECT_EQ(c.deformTerrain(stale, change, limits.auth_token).error_code(),
            grpc::StatusCode::FAILED_PRECONDITION);
  auto outside = edit;
  outside.set_x0(195);
  EXPECT_EQ(c.deformTerrain(outside, change, limits.auth_token).error_code(),
            grpc::StatusCode::INVALID_ARGUMENT);
  auto miscounted = edit;
  miscounted.add_heights(1);
  EXPECT_EQ(c.deformTerrain(miscounted, change, limits.auth_token).error_code(),
            grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(s.terrain().version(), 1u);
  EXPECT_EQ(allTiles(s).at({0, 1, 1}).data(), before.at({0, 1, 1}).data());

  auto current = edit;
  current.set_expected_version(1);
  ASSERT_TRUE(c.deformTerrain(current, change, limits.auth_token).ok());
  EXPECT_EQ(change.version(), 2u);
  EXPECT_NE(allTiles(s).at({0, 1, 1}).data(), before.at({0, 1, 1}).data());
}

// Secure by default: with no token configured, the mutating calls are refused unless the
// operator opened them on purpose.
TEST(Deform, ClosedWithoutATokenUnlessOpened) {
  TestServer closed;
  client::Client c(closed.target());
  const auto before = allTiles(closed);
  v1::TerrainChange change;
  const grpc::Status st = c.deformTerrain(crater(100, 100, 6, 50), change);
  EXPECT_EQ(st.error_code(), grpc::StatusCode::PERMISSION_DENIED) << st.error_message();
  EXPECT_NE(st.error_message().find("--auth-token-file"), std::string::npos) << st.error_message();
  EXPECT_EQ(closed.terrain().version(), 1u);
  EXPECT_EQ(allTiles(closed).at({0, 1, 1}).data(), before.at({0, 1, 1}).data());
  auto stub = v1::Terralux::NewStub(grpc::CreateChannel(closed.target(), grpc::InsecureChannelCredentials()));
  grpc::ClientContext context;
  v1::ClearCacheResponse cleared;
  EXPECT_EQ(stub->ClearCache(&context, v1::ClearCacheRequest(), &cleared).error_code(),
            grpc::StatusCode::PERMISSION_DENIED);
  TestServer open(2, openToEdits());
  client::Client o(open.target());
  EXPECT_TRUE(o.deformTerrain(crater(100, 100, 6, 50), change).ok());
}

// An edit whose sum would pass the largest float: INVALID_ARGUMENT saying so, the terrain
// unchanged (it used to answer OK with the samples turned into voids).
TEST(Deform, AnEditThatOverflowsAHeightIsRefusedAndChangesNothing) {
  TestServer s(2, openToEdits());
  client::Client c(s.target());
  v1::DeformTerrainRequest d;
  d.set_terrain("demo");
  d.set_width(3);
  d.set_height(3);
  d.set_mode(v1::DEFORM_MODE_ADD);
  d.add_heights(3e38f);
  v1::TerrainChange change;
  ASSERT_TRUE(c.deformTerrain(d, change).ok());
  const grpc::Status st = c.deformTerrain(d, change);
  EXPECT_EQ(st.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << st.error_message();
  EXPECT_NE(st.error_message().find("past the largest float"), std::string::npos)
      << st.error_message();
  EXPECT_EQ(s.terrain().version(), 2u);
  std::shared_lock lock(s.terrain().editMutex());
  EXPECT_FALSE(s.terrain().heldLevel(0).isVoid(1, 1));
}

// An edit of more samples than the server's limit (4 M by default; 16 here) is refused with
// RESOURCE_EXHAUSTED before anything changes; one at the limit is made.
TEST(Deform, AnEditOverTheSampleLimitIsRefusedAndChangesNothing) {
  ServiceLimits limits = openToEdits();
  limits.max_edit_samples = 16;
  TestServer s(2, limits);
  client::Client c(s.target());
  v1::DeformTerrainRequest d;
  d.set_terrain("demo");
  d.set_width(4);
  d.set_height(4);
  d.set_mode(v1::DEFORM_MODE_ADD);
  d.add_heights(1);
  v1::TerrainChange change;
  ASSERT_TRUE(c.deformTerrain(d, change).ok());
  EXPECT_EQ(s.terrain().version(), 2u);
  d.set_width(5);
  const grpc::Status st = c.deformTerrain(d, change);
  EXPECT_EQ(st.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED) << st.error_message();
  EXPECT_NE(st.error_message().find("20 samples"), std::string::npos) << st.error_message();
  EXPECT_EQ(s.terrain().version(), 2u);
}

TEST(Deform, SameEditsInTheSameOrderGiveTheSameDigest) {
  TestServer a(2, openToEdits()), b(2, openToEdits());
  client::Client ca(a.target()), cb(b.target());
  v1::TerrainChange x, y;
  ASSERT_TRUE(ca.deformTerrain(crater(50, 50, 5, 30), x).ok());
  ASSERT_TRUE(cb.deformTerrain(crater(50, 50, 5, 30), y).ok());
  EXPECT_EQ(x.edit_digest(), y.edit_digest());
  ASSERT_TRUE(ca.deformTerrain(crater(120, 60, 5, 30), x).ok());
  ASSERT_TRUE(cb.deformTerrain(crater(120, 61, 5, 30), y).ok());  // a different edit
  EXPECT_EQ(x.version(), y.version());
  EXPECT_NE(x.edit_digest(), y.edit_digest());
}

TEST(StreamLimits, AClientGetsNoMoreThanItsStreamsAndOneFreesAPlace) {
  ServiceLimits limits = openToEdits();
  limits.max_streams_per_client = 2;
  TestServer s(2, limits);
  auto channel = grpc::CreateChannel(s.target(), grpc::InsecureChannelCredentials());
  auto stub = v1::Terralux::NewStub(channel);
  v1::WatchTerrainRequest req;
  req.set_terrain("demo");
  client::Client c(s.target());
  v1::TerrainChange change;
  // Three watches at once: after an edit, exactly two hear it and one was refused.
  grpc::ClientContext contexts[3];
  std::vector<std::unique_ptr<grpc::ClientReader<v1::TerrainChange>>> readers;
  for (auto& ctx : contexts) readers.push_back(stub->WatchTerrain(&ctx, req));
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  ASSERT_TRUE(c.deformTerrain(crater(60, 60, 4, 20), change).ok());
  int heard = 0, refused = 0, open = -1;
  bool finished[3] = {false, false, false};
  for (int i = 0; i < 3; ++i) {
    v1::TerrainChange got;
    if (readers[i]->Read(&got)) {
      ++heard;
      open = i;
    } else {
      finished[i] = true;
      refused += readers[i]->Finish().error_code() == grpc::StatusCode::RESOURCE_EXHAUSTED;
    }
  }
  EXPECT_EQ(heard, 2);
  EXPECT_EQ(refused, 1);
  // A stream of lightmaps counts too.
  v1::StreamLightmapsRequest lm;
  lm.set_terrain("demo");
  lm.mutable_lighting()->mutable_sun()->set_elevation_deg(30);
  EXPECT_EQ(c.streamLightmaps(lm, [](const v1::LightmapTile&) {}).error_code(),
            grpc::StatusCode::RESOURCE_EXHAUSTED);
  ASSERT_GE(open, 0);
  contexts[open].TryCancel();
  readers[open]->Finish();
  finished[open] = true;
  bool served = false;
  for (int attempt = 0; attempt < 20 && !served; ++attempt) {
    served = c.streamLightmaps(lm, [](const v1::LightmapTile&) {}).ok();
    if (!served) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  EXPECT_TRUE(served) << "a closed stream must free its place";
  for (int i = 0; i < 3; ++i)
    if (!finished[i]) {
      contexts[i].TryCancel();
      readers[i]->Finish();
    }
}

}  // namespace
}  // namespace terralux::service
