// A user's integration test: terralux's server in this process on its demo terrain, reached
// through the in-process channel; a lightmap, a stream of lightmaps, an edit seen by a watch.
#include <gtest/gtest.h>

#include <terralux/client.h>
#include <terralux/service/embedded_server.h>
#include <terralux/version.h>

#include <chrono>
#include <string>
#include <thread>

namespace {

terralux::service::EmbeddedServerSettings smallDemo() {
  terralux::service::EmbeddedServerSettings s;
  s.demo.width = s.demo.height = 160;
  s.load.terrain.tile_size = 64;
  s.workers = 2;
  s.listen.clear();                 // the in-process channel only
  s.limits.open_mutations = true;   // this test edits the terrain
  s.log = [](const std::string&) {};
  return s;
}

TEST(MyGame, GetsLitTilesFromAnInProcessTerralux) {
  EXPECT_STREQ(TERRALUX_VERSION, "0.1.0");
  terralux::service::EmbeddedServer server(smallDemo());
  terralux::client::Client client(server.channel());

  terralux::v1::GetLightmapRequest one;
  one.set_terrain("demo");
  one.mutable_lighting()->mutable_sun()->set_azimuth_deg(135);
  one.mutable_lighting()->mutable_sun()->set_elevation_deg(30);
  terralux::v1::LightmapTile tile;
  ASSERT_TRUE(client.getLightmap(one, tile).ok());
  EXPECT_EQ(tile.width(), 65);
  EXPECT_EQ(tile.data().size(), 65u * 65u * 6u);  // RGB half floats

  terralux::v1::StreamLightmapsRequest many;
  many.set_terrain("demo");
  many.set_x1(1);
  many.set_y1(1);
  *many.mutable_lighting() = one.lighting();
  int tiles = 0;
  ASSERT_TRUE(client.streamLightmaps(many, [&](const terralux::v1::LightmapTile&) { ++tiles; }).ok());
  EXPECT_EQ(tiles, 4);

  terralux::v1::TerrainChange seen;
  std::thread watcher([&] {
    terralux::v1::WatchTerrainRequest w;
    w.set_terrain("demo");
    client.watchTerrain(w, [&](const terralux::v1::TerrainChange& c) {
      seen = c;
      return false;
    });
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  terralux::v1::DeformTerrainRequest crater;
  crater.set_terrain("demo");
  crater.set_x0(70);
  crater.set_y0(70);
  crater.set_width(9);
  crater.set_height(9);
  crater.set_mode(terralux::v1::DEFORM_MODE_ADD);
  crater.add_heights(-50);
  terralux::v1::TerrainChange change;
  ASSERT_TRUE(client.deformTerrain(crater, change).ok());
  watcher.join();
  EXPECT_EQ(seen.version(), change.version());
  EXPECT_GT(seen.invalidated_size(), 0);
}

}  // namespace
