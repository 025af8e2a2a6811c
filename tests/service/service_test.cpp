// The tile service end to end: a real gRPC server on a loopback port picked by the OS, the
// client library against it, results compared with the engine called directly.
#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <thread>

#include "client.h"
#include "engine/terrain_generator.h"
#include "geo/sun_position.h"
#include "service/tile_encoding.h"
#include "service/tile_service.h"
#include "test_server.h"

namespace terralux::service {
namespace {

v1::StreamLightmapsRequest region(int x0, int y0, int x1, int y1) {
  v1::StreamLightmapsRequest r;
  r.set_terrain("demo");
  r.set_x0(x0);
  r.set_y0(y0);
  r.set_x1(x1);
  r.set_y1(y1);
  *r.mutable_lighting() = lighting();
  return r;
}

// A stream far longer than any test reads: 16 tiles x 201 azimuth steps = 3216 tiles.
v1::StreamLightmapsRequest longSeries() {
  auto r = region(0, 0, 3, 3);
  r.set_steps(200);
  r.set_azimuth_end_deg(300);
  return r;
}

// The whole level lit at once by the engine, with the parameters lighting() stands for.
Lightmap wholeLevel(const TestServer& s) {
  InlineExecutor ex;
  return relight(levelGeometry(s.terrain().heldLevel(0)), protoDefaultLighting(135, 30), ex);
}

TEST(Service, ListAndGetTerrain) {
  TestServer s;
  client::Client c(s.target());
  std::vector<v1::TerrainInfo> all;
  ASSERT_TRUE(c.listTerrains(all).ok());
  ASSERT_EQ(all.size(), 1u);
  EXPECT_EQ(all[0].name(), "demo");
  EXPECT_EQ(all[0].width(), 200);
  EXPECT_EQ(all[0].tile_size(), 64);
  EXPECT_EQ(all[0].tiles_x(), 4);  // ceil(199 / 64)
  EXPECT_EQ(all[0].levels(), 3);   // 200 -> 100 -> 50 samples
  v1::TerrainInfo info;
  EXPECT_EQ(c.getTerrain("nope", info).error_code(), grpc::StatusCode::NOT_FOUND);
}

// Every streamed tile equals, bit for bit, the engine's relight of that window; and the
// stitched region equals the whole level lit at once within 1e-5 relative.
TEST(Service, StreamedTilesEqualTheEngine) {
  TestServer s;
  client::Client c(s.target());
  const auto req = region(0, 0, 3, 3);
  const LightingParams params = protoDefaultLighting(135, 30);
  InlineExecutor ex;
  const LightingGeometry g = levelGeometry(s.terrain().heldLevel(0));
  client::Mosaic mosaic(64, 0, 0, 3, 3, 200, 200);
  int tiles = 0;
  const grpc::Status st = c.streamLightmaps(req, [&](const v1::LightmapTile& tile) {
    ++tiles;
    // Tiles of 64 texels, 65 samples, fewer at the east and south edges of the 200 x 200 level.
    const int x0 = 64 * tile.tile().x(), y0 = 64 * tile.tile().y();
    const Window w{x0, y0, std::min(65, 200 - x0), std::min(65, 200 - y0)};
    const auto expected = engineWindow(g, w, params);
    const auto got = client::decodeRgb(tile);
    ASSERT_EQ(got.size(), expected.size() * 3);
    EXPECT_EQ(std::memcmp(got.data(), expected.data(), got.size() * 4), 0)
        << "tile " << tile.tile().x() << "," << tile.tile().y();
    mosaic.place(tile);
  });
  ASSERT_TRUE(st.ok()) << st.error_message();
  EXPECT_EQ(tiles, 16);
  const Lightmap whole = relight(g, params, ex);
  double worst = 0;
  for (std::size_t i = 0; i < whole.irradiance.size(); ++i)
    for (int ch = 0; ch < 3; ++ch) {
      const double a = whole.irradiance[i][ch], b = mosaic.rgb()[i * 3 + ch];
      worst = std::max(worst, std::fabs(a - b) / std::max(std::fabs(a), 1e-3));
    }
  EXPECT_LT(worst, 1e-5);
}

// Neighbouring tiles share their edge samples, value for value.
TEST(Service, SharedEdgesAreIdentical) {
  TestServer s;
  client::Client c(s.target());
  std::map<std::pair<int, int>, v1::LightmapTile> got;
  ASSERT_TRUE(c.streamLightmaps(region(0, 0, 1, 1), [&](const v1::LightmapTile& t) {
                 got[{t.tile().x(), t.tile().y()}] = t;
               }).ok());
  const auto a = client::decodeRgb(got[{0, 0}]), b = client::decodeRgb(got[{1, 0}]);
  for (int r = 0; r < 65; ++r)
    EXPECT_EQ(a[(r * 65 + 64) * 3 + 1], b[(r * 65 + 0) * 3 + 1]) << "row " << r;
  v1::ElevationTile e0, e1;
  v1::GetElevationTileRequest q;
  q.set_terrain("demo");
  q.mutable_tile()->set_x(0);
  ASSERT_TRUE(c.getElevationTile(q, e0).ok());
  q.mutable_tile()->set_x(1);
  ASSERT_TRUE(c.getElevationTile(q, e1).ok());
  ASSERT_EQ(e0.heights_size(), 65 * 65);
  for (int r = 0; r < 65; ++r) EXPECT_EQ(e0.heights(r * 65 + 64), e1.heights(r * 65));
  EXPECT_EQ(e0.heights(0), s.terrain().heldLevel(0).at(0, 0));
}

TEST(Service, GetLightmapAndHorizonTile) {
  TestServer s;
  client::Client c(s.target());
  v1::GetLightmapRequest req;
  req.set_terrain("demo");
  req.mutable_tile()->set_level(1);
  req.mutable_tile()->set_x(1);
  *req.mutable_lighting() = lighting();
  req.mutable_lighting()->set_encoding(v1::ENCODING_SRGB8);
  v1::LightmapTile tile;
  ASSERT_TRUE(c.getLightmap(req, tile).ok());
  EXPECT_EQ(tile.width(), 100 - 64);  // level 1 is 100 samples wide
  EXPECT_EQ(tile.data().size(), static_cast<std::size_t>(tile.width() * tile.height() * 3));
  EXPECT_FALSE(tile.stats().horizon_cache_hit());
  ASSERT_TRUE(c.getLightmap(req, tile).ok());
  EXPECT_TRUE(tile.stats().horizon_cache_hit());  // a new request only relights
  v1::GetHorizonTileRequest h;
  h.set_terrain("demo");
  v1::HorizonTile ht;
  ASSERT_TRUE(c.getHorizonTile(h, ht).ok());
  EXPECT_EQ(ht.directions(), 16);
  EXPECT_EQ(ht.angles().size(), 65u * 65 * 16);
  EXPECT_EQ(ht.normals().size(), 65u * 65 * 12);
}

// GetHorizonTile's contents, decoded as the proto documents them, on an inner tile: plane k
// holds the engine's horizons at azimuth k * 360 / D on the same window of the level (bytes
// round((deg + 90) * 255 / 180), within half a step; half floats in radians, within 2^-11
// relative), rays marched here at that azimuth (referenceHorizon) agree with each plane, and
// the normals are Horn's of the heights (heightfield.h: weights 1, 2, 1 over the 3 x 3).
TEST(Service, HorizonTileHoldsTheEngineHorizonsAndNormals) {
  TestServer s;
  client::Client c(s.target());
  const Heightfield& f = s.terrain().heldLevel(0);
  InlineExecutor ex;
  const HorizonField truth = makeHorizonMethod("sweep")->compute(f, HorizonOptions{}, ex);
  const int x0 = 64, y0 = 64, size = 65;  // tile (1, 1) of tiles of 64
  const std::size_t n = size * size;
  v1::GetHorizonTileRequest h;
  h.set_terrain("demo");
  h.mutable_tile()->set_x(1);
  h.mutable_tile()->set_y(1);
  for (const bool half : {false, true}) {
    SCOPED_TRACE(half ? "half floats" : "bytes");
    h.set_half_float(half);
    v1::HorizonTile ht;
    ASSERT_TRUE(c.getHorizonTile(h, ht).ok());
    ASSERT_EQ(ht.directions(), 16);
    ASSERT_EQ(ht.width(), size);
    ASSERT_EQ(ht.angles().size(), n * 16 * (half ? 2 : 1));
    // The tile's angle (degrees) of direction k at sample (col, row) of the tile.
    auto angle = [&](int k, int col, int row) {
      const std::size_t i = k * n + static_cast<std::size_t>(row) * size + col;
      if (!half) return static_cast<std::uint8_t>(ht.angles()[i]) * 180.0 / 255 - 90;
      std::uint16_t bits;
      std::memcpy(&bits, ht.angles().data() + 2 * i, 2);
      return degrees(fromHalf(bits));
    };
    double worst = 0, worstRay = 0;
    for (int k = 0; k < 16; ++k) {
      const double azimuth = radians(k * 360.0 / 16);
      EXPECT_NEAR(truth.azimuth(k), azimuth, 1e-12);
      for (int row = 0; row < size; ++row)
        for (int col = 0; col < size; ++col) {
          const double want = degrees(truth.at(k, x0 + col, y0 + row));
          const double allowed = half ? std::fabs(want) * std::ldexp(1.0, -11) : 90.0 / 255;
          worst = std::max(worst, std::fabs(angle(k, col, row) - want) / (allowed + 1e-4));
        }
      // A ray marched here through every eighth sample: the mean over the plane's 9 x 9.
      double mean = 0;
      for (int row = 0; row < size; row += 8)
        for (int col = 0; col < size; col += 8)
          mean += std::fabs(angle(k, col, row) -
                            degrees(referenceHorizon(f, x0 + col, y0 + row, azimuth, {}))) / 81;
      worstRay = std::max(worstRay, mean);
    }
    std::printf("  %s: worst error / allowed %.2f; mean against marched rays %.3f degrees\n",
                half ? "half floats" : "bytes", worst, worstRay);
    EXPECT_LE(worst, 1.0);
    EXPECT_LT(worstRay, 0.5);
  }
  v1::HorizonTile ht;
  ASSERT_TRUE(c.getHorizonTile(h, ht).ok());
  ASSERT_EQ(ht.normals().size(), n * 12);
  double worst = 0;
  for (int row = 0; row < size; ++row)
    for (int col = 0; col < size; ++col) {
      auto z = [&](int dc, int dr) { return double{f.at(x0 + col + dc, y0 + row + dr)}; };
      const double dzdx =
          (z(1, -1) - z(-1, -1) + 2 * (z(1, 0) - z(-1, 0)) + z(1, 1) - z(-1, 1)) / (8 * f.dx());
      const double dzdy =  // rows run south
          -(z(-1, 1) - z(-1, -1) + 2 * (z(0, 1) - z(0, -1)) + z(1, 1) - z(1, -1)) / (8 * f.dy());
      const double norm = std::sqrt(dzdx * dzdx + dzdy * dzdy + 1);
      const double want[3] = {-dzdx / norm, -dzdy / norm, 1 / norm};
      float got[3];
      std::memcpy(got, ht.normals().data() + (static_cast<std::size_t>(row) * size + col) * 12, 12);
      for (int i = 0; i < 3; ++i) worst = std::max(worst, std::fabs(got[i] - want[i]));
    }
  EXPECT_LT(worst, 1e-6);
}

TEST(Service, BadRequestsGetTheRightStatus) {
  ServiceLimits limits;
  limits.max_stream_tiles = 20;
  limits.max_steps = 4;
  TestServer s(2, limits);
  client::Client c(s.target());
  auto code = [&](v1::StreamLightmapsRequest r) {
    return c.streamLightmaps(r, [](const v1::LightmapTile&) {}).error_code();
  };
  auto r = region(0, 0, 0, 0);
  r.set_terrain("nope");
  EXPECT_EQ(code(r), grpc::StatusCode::NOT_FOUND);
  EXPECT_EQ(code(region(0, 0, 4, 0)), grpc::StatusCode::INVALID_ARGUMENT);  // x out of range
  r = region(0, 0, 0, 0);
  r.set_level(7);
  EXPECT_EQ(code(r), grpc::StatusCode::INVALID_ARGUMENT);
  r = region(0, 0, 0, 0);
  r.mutable_lighting()->clear_sun();
  EXPECT_EQ(code(r), grpc::StatusCode::INVALID_ARGUMENT);
  r = region(0, 0, 0, 0);
  r.mutable_lighting()->set_turbidity(50);
  EXPECT_EQ(code(r), grpc::StatusCode::INVALID_ARGUMENT);
  r = region(0, 0, 0, 0);
  r.mutable_lighting()->mutable_sun()->set_elevation_deg(120);
  EXPECT_EQ(code(r), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(code(region(0, 0, 3, 3)), grpc::StatusCode::OK);  // 16 tiles: within the limit
  r = region(0, 0, 3, 3);  // 16 tiles: within 20
  r.set_steps(2);          // 48 tiles: over
  EXPECT_EQ(code(r), grpc::StatusCode::RESOURCE_EXHAUSTED);
  r = region(0, 0, 0, 0);
  r.set_steps(9);
  EXPECT_EQ(code(r), grpc::StatusCode::RESOURCE_EXHAUSTED);
  v1::GetLightmapRequest g;
  g.set_terrain("demo");
  g.mutable_tile()->set_y(-1);
  *g.mutable_lighting() = lighting();
  v1::LightmapTile t;
  grpc::Status st = c.getLightmap(g, t);
  EXPECT_EQ(st.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(st.error_message().find("out of range"), std::string::npos) << st.error_message();
}

// 8 clients streaming at once all get complete, correct results, and the level's horizons
// are computed once.
TEST(Service, ConcurrentStreamsShareOneComputation) {
  TestServer s;
  const Lightmap whole = wholeLevel(s);
  std::vector<std::thread> clients;
  std::atomic<int> complete{0};
  for (int i = 0; i < 8; ++i)
    clients.emplace_back([&] {
      client::Client c(s.target());
      client::Mosaic m(64, 0, 0, 3, 3, 200, 200);
      const grpc::Status st =
          c.streamLightmaps(region(0, 0, 3, 3), [&](const v1::LightmapTile& t) { m.place(t); });
      if (!st.ok() || m.placed() != 16) return;
      for (std::size_t k = 0; k < whole.irradiance.size(); k += 97)
        if (std::fabs(whole.irradiance[k].g - m.rgb()[k * 3 + 1]) >
            1e-5 * std::max(1.0f, whole.irradiance[k].g))
          return;
      ++complete;
    });
  for (auto& t : clients) t.join();
  EXPECT_EQ(complete.load(), 8);
  EXPECT_EQ(s.cache.computations(), 1);
}

// A cancelled stream stops its queued work: the remaining jobs are dropped, not computed.
TEST(Service, CancellationFreesTheWorkers) {
  ServiceLimits limits;
  limits.max_stream_tiles = 100000;
  TestServer s(1, limits);
  client::Client c(s.target());
  const auto req = longSeries();
  grpc::ClientContext ctx;
  auto reader = c.stub().StreamLightmaps(&ctx, req);
  v1::LightmapTile tile;
  int read = 0;
  while (read < 3 && reader->Read(&tile)) ++read;
  ctx.TryCancel();
  while (reader->Read(&tile)) {
  }
  EXPECT_EQ(reader->Finish().error_code(), grpc::StatusCode::CANCELLED);
  for (int i = 0; i < 200 && (s.pool.busy() > 0 || s.pool.queued() > 0); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  EXPECT_EQ(s.pool.queued(), 0u);
  EXPECT_LT(s.service.computedTiles(), 200);  // far fewer than the 3216 asked for
}

// Shutting down: a stream in flight past the grace period ends with UNAVAILABLE and drops
// its queued work; a new stream is refused with UNAVAILABLE.
TEST(Service, ShutdownEndsStreamsWithUnavailable) {
  ServiceLimits limits;
  limits.max_stream_tiles = 100000;
  TestServer s(1, limits);
  client::Client c(s.target());
  const auto req = longSeries();
  grpc::ClientContext ctx;
  auto reader = c.stub().StreamLightmaps(&ctx, req);
  v1::LightmapTile tile;
  ASSERT_TRUE(reader->Read(&tile));
  s.service.beginShutdown(std::chrono::milliseconds(0));
  while (reader->Read(&tile)) {
  }
  const grpc::Status st = reader->Finish();
  EXPECT_EQ(st.error_code(), grpc::StatusCode::UNAVAILABLE) << st.error_message();
  EXPECT_NE(st.error_message().find("shutting down"), std::string::npos);
  EXPECT_EQ(c.streamLightmaps(region(0, 0, 0, 0), [](const v1::LightmapTile&) {}).error_code(),
            grpc::StatusCode::UNAVAILABLE);
}

// UTC times: the sun from the ephemeris at the terrain (or a given place for terrains
// without a CRS), a series over a day in steps, a bad time refused, night not an error.
TEST(Service, TimesAndTimeSeries) {
  TestServer s;
  client::Client c(s.target());
  v1::GetLightmapRequest one;
  one.set_terrain("demo");
  one.mutable_lighting()->set_time("2024-06-21T10:00:00Z");
  v1::LightmapTile tile;
  grpc::Status st = c.getLightmap(one, tile);
  EXPECT_EQ(st.error_code(), grpc::StatusCode::INVALID_ARGUMENT);  // demo has no CRS
  EXPECT_NE(st.error_message().find("latitude_deg"), std::string::npos) << st.error_message();
  one.mutable_lighting()->set_latitude_deg(46.5);
  one.mutable_lighting()->set_longitude_deg(8.0);
  ASSERT_TRUE(c.getLightmap(one, tile).ok());
  geo::Observer where;
  where.latitude_deg = 46.5;
  where.longitude_deg = 8.0;
  where.height_m = 0.5 * (s.terrain().minHeight() + s.terrain().maxHeight());
  const auto expected = geo::sunPosition(geo::parseIso8601("2024-06-21T10:00:00Z"), where);
  EXPECT_NEAR(tile.sun_elevation_deg(), expected.elevation_deg, 1e-9);
  EXPECT_NEAR(tile.sun_azimuth_deg(), expected.azimuth_deg, 1e-9);
  one.mutable_lighting()->set_time("21 June 2024, 10 o'clock");
  st = c.getLightmap(one, tile);
  EXPECT_EQ(st.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(st.error_message().find("ISO 8601"), std::string::npos) << st.error_message();

  auto series = region(0, 0, 1, 0);
  series.mutable_lighting()->clear_sun();
  series.mutable_lighting()->set_time("2024-06-21T00:00:00Z");  // 01:00 local: night
  series.mutable_lighting()->set_latitude_deg(46.5);
  series.mutable_lighting()->set_longitude_deg(8.0);
  series.set_time_end("2024-06-21T12:00:00Z");
  series.set_steps(2);
  std::map<int, std::vector<double>> elevation;
  std::map<int, float> brightest;
  ASSERT_TRUE(c.streamLightmaps(series, [&](const v1::LightmapTile& t) {
                 elevation[t.step()].push_back(t.sun_elevation_deg());
                 const auto px = client::decodeRgb(t);
                 brightest[t.step()] =
                     std::max(brightest[t.step()], *std::max_element(px.begin(), px.end()));
                 EXPECT_EQ(t.time(), t.step() == 0   ? "2024-06-21T00:00:00Z"
                                     : t.step() == 1 ? "2024-06-21T06:00:00Z"
                                                     : "2024-06-21T12:00:00Z");
               }).ok());
  ASSERT_EQ(elevation.size(), 3u);
  EXPECT_LT(elevation[0][0], -10);  // night
  EXPECT_GT(elevation[2][0], 60);   // noon at 46.5 N on the solstice: 67 degrees
  EXPECT_EQ(brightest[0], 0.0f);    // dark, not an error
  EXPECT_GT(brightest[2], brightest[1]);
}

// Horizons on disk survive a restart; a damaged file is detected and recomputed, not served.
TEST(Service, DiskCacheSurvivesRestartsAndRejectsDamage) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("terralux-cache-test-" + std::to_string(getpid()));
  std::filesystem::remove_all(dir);
  auto fetch = [](TestServer& s) {
    client::Client c(s.target());
    v1::GetLightmapRequest req;
    req.set_terrain("demo");
    *req.mutable_lighting() = lighting();
    v1::LightmapTile tile;
    EXPECT_TRUE(c.getLightmap(req, tile).ok());
    return client::decodeRgb(tile);
  };
  std::vector<float> first;
  {
    DiskCache disk(dir);
    TestServer s(2, {}, &disk);
    first = fetch(s);
    EXPECT_EQ(s.cache.diskHits(), 0);
  }
  ASSERT_EQ(std::distance(std::filesystem::directory_iterator(dir), {}), 1);
  const auto file = std::filesystem::directory_iterator(dir)->path();
  {
    DiskCache disk(dir);
    TestServer s(2, {}, &disk);  // a restart
    EXPECT_EQ(fetch(s), first);
    EXPECT_EQ(s.cache.diskHits(), 1);
  }
  {  // flip one byte in the middle of the angles
    std::fstream f(file, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(static_cast<std::streamoff>(std::filesystem::file_size(file) / 2));
    f.put('\x7f');
  }
  {
    DiskCache disk(dir);
    TestServer s(2, {}, &disk);
    EXPECT_EQ(fetch(s), first);  // recomputed, identical
    EXPECT_EQ(s.cache.diskHits(), 0);
    EXPECT_EQ(disk.corruptFiles(), 1);
  }
  {
    DiskCache disk(dir);  // the recomputed file was written back, intact
    TestServer s(2, {}, &disk);
    EXPECT_EQ(fetch(s), first);
    EXPECT_EQ(s.cache.diskHits(), 1);
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace terralux::service
