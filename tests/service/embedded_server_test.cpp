// The embeddable server (service/embedded_server.h), as a user's integration test drives it:
// started in the process on the demo terrain, reached on a loopback port and through the
// in-process channel (no socket), which serve the same bytes; a stream of lightmaps; an edit
// seen by a watch; stopped by its destructor while a stream is open. Bad settings throw.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "client.h"
#include "scratch_dir.h"
#include "test_rasters.h"
#include "geo/raster_io.h"
#include "service/embedded_server.h"

namespace terralux::service {
namespace embedded_server_test {

EmbeddedServerSettings small() {
  EmbeddedServerSettings s;
  s.demo.width = s.demo.height = 160;
  s.load.terrain.tile_size = 64;
  s.workers = 2;
  s.limits.open_mutations = true;
  s.log = [](const std::string&) {};
  return s;
}

v1::GetLightmapRequest tile(int x, int y) {
  v1::GetLightmapRequest r;
  r.set_terrain("demo");
  r.mutable_tile()->set_x(x);
  r.mutable_tile()->set_y(y);
  r.mutable_lighting()->mutable_sun()->set_azimuth_deg(135);
  r.mutable_lighting()->mutable_sun()->set_elevation_deg(25);
  return r;
}

TEST(EmbeddedServer, ThePortAndTheInProcessChannelServeTheSameTiles) {
  EmbeddedServer server(small());
  ASSERT_GT(server.port(), 0);
  EXPECT_EQ(server.target(), "127.0.0.1:" + std::to_string(server.port()));
  client::Client overSocket(server.target()), inProcess(server.channel());
  v1::TerrainInfo info;
  ASSERT_TRUE(inProcess.getTerrain("demo", info).ok());
  EXPECT_EQ(info.width(), 160);
  EXPECT_EQ(info.tile_size(), 64);
  for (int y = 0; y < info.tiles_y(); ++y)
    for (int x = 0; x < info.tiles_x(); ++x) {
      v1::LightmapTile a, b;
      ASSERT_TRUE(overSocket.getLightmap(tile(x, y), a).ok());
      ASSERT_TRUE(inProcess.getLightmap(tile(x, y), b).ok());
      EXPECT_EQ(a.data(), b.data()) << x << "," << y;
      EXPECT_GT(a.data().size(), 0u);
    }
  v1::StreamLightmapsRequest sr;
  sr.set_terrain("demo");
  sr.set_x1(info.tiles_x() - 1);
  sr.set_y1(info.tiles_y() - 1);
  *sr.mutable_lighting() = tile(0, 0).lighting();
  sr.mutable_lighting()->mutable_sun()->set_azimuth_deg(90);
  sr.set_azimuth_end_deg(180);
  sr.set_steps(2);
  int streamed = 0;
  ASSERT_TRUE(inProcess.streamLightmaps(sr, [&](const v1::LightmapTile&) { ++streamed; }).ok());
  EXPECT_EQ(streamed, info.tiles_x() * info.tiles_y() * 3);
}

TEST(EmbeddedServer, AnEditIsSeenByAWatchOverTheInProcessChannel) {
  EmbeddedServerSettings s = small();
  s.listen.clear();  // no socket at all
  EmbeddedServer server(s);
  EXPECT_EQ(server.port(), 0);
  EXPECT_EQ(server.target(), "");
  client::Client c(server.channel());
  std::atomic<bool> watching{false};
  v1::TerrainChange seen;
  std::thread watcher([&] {
    v1::WatchTerrainRequest w;
    w.set_terrain("demo");
    c.watchTerrain(w, [&](const v1::TerrainChange& change) {
      seen = change;
      return false;
    });
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // the watch is open
  v1::DeformTerrainRequest edit;
  edit.set_terrain("demo");
  edit.set_x0(40);
  edit.set_y0(40);
  edit.set_width(9);
  edit.set_height(9);
  edit.set_mode(v1::DEFORM_MODE_ADD);
  edit.add_heights(-60);
  v1::TerrainChange change;
  ASSERT_TRUE(c.deformTerrain(edit, change).ok());
  watcher.join();
  EXPECT_EQ(seen.version(), change.version());
  EXPECT_EQ(change.version(), 2u);
  EXPECT_GT(seen.invalidated_size(), 0);
}

TEST(EmbeddedServer, StopsWithAStreamOpenAndRefusesBadSettings) {
  auto server = std::make_optional<EmbeddedServer>(small());
  // A plain stub, without the client library's retries and wait for a server, so that the
  // watch's end is the server's.
  auto stub = v1::Terralux::NewStub(
      grpc::CreateChannel(server->target(), grpc::InsecureChannelCredentials()));
  grpc::ClientContext context;
  v1::WatchTerrainRequest w;
  w.set_terrain("demo");
  auto reader = stub->WatchTerrain(&context, w);
  grpc::Status ended;
  std::thread watcher([&] {
    v1::TerrainChange change;
    while (reader->Read(&change)) {
    }
    ended = reader->Finish();
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // the watch is open
  const auto t0 = std::chrono::steady_clock::now();
  server.reset();  // as the end of a test's scope stops it
  // At once: streams are ended, not waited for until gRPC's 2 s shutdown deadline.
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::milliseconds(1500));
  watcher.join();
  EXPECT_EQ(ended.error_code(), grpc::StatusCode::UNAVAILABLE) << ended.error_message();

  EmbeddedServerSettings bad = small();
  bad.terrains = {"alps=/nonexistent/dem.tif"};
  EXPECT_ANY_THROW(EmbeddedServer{bad});
  bad.terrains = {"no-equals-sign"};
  EXPECT_THROW(EmbeddedServer{bad}, std::invalid_argument);
  bad.terrains = {};
  bad.listen = "256.1.1.1:0";
  EXPECT_THROW(EmbeddedServer{bad}, std::runtime_error);
}

TEST(EmbeddedServer, ServesTheRastersItIsGivenAndNoDemo) {
  const auto path = test::scratchDir("terralux-embedded-") / "ramp.tif";
  std::vector<float> heights(40 * 30);
  for (std::size_t i = 0; i < heights.size(); ++i) heights[i] = static_cast<float>(i % 40);
  test::writeRaster(path, 40, 30, heights, {0, 10, 0, 0, 0, -10}, 0);
  EmbeddedServerSettings s = small();
  s.terrains = {"ramp=" + path.string()};
  EmbeddedServer server(s);
  client::Client c(server.channel());
  std::vector<v1::TerrainInfo> all;
  ASSERT_TRUE(c.listTerrains(all).ok());
  ASSERT_EQ(all.size(), 1u);
  EXPECT_EQ(all[0].name(), "ramp");
  EXPECT_EQ(all[0].width(), 40);
  EXPECT_EQ(all[0].height(), 30);
}

// Not an assertion: what a user's test pays to start a server and get its first tile, each
// way (printed for docs/service.md).
TEST(EmbeddedServer, StartToFirstLightmap) {
  for (const bool inProcess : {true, false}) {
    const auto t0 = std::chrono::steady_clock::now();
    EmbeddedServer server(small());
    auto c = inProcess ? std::make_unique<client::Client>(server.channel())
                       : std::make_unique<client::Client>(server.target());
    v1::LightmapTile t;
    ASSERT_TRUE(c->getLightmap(tile(0, 0), t).ok());
    std::printf("  start to first lightmap (%s): %.1f ms\n", inProcess ? "in-process" : "loopback port",
                std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
}

}  // namespace embedded_server_test
}  // namespace terralux::service
