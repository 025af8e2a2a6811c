// The service under hostile input: log lines a client cannot forge, messages
// without server paths, replies over the message limit refused as what they are.
#include <gdal.h>
#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <mutex>

#include "client.h"
#include "engine/terrain_generator.h"
#include "geo/raster_io.h"
#include "geo/raster_source.h"
#include "service/disk_cache.h"
#include "service/request_log.h"
#include "test_server.h"

namespace terralux::service {
namespace {

namespace fs = std::filesystem;

// The lines a server logged, captured.
struct CapturedLog {
  RequestLog::Sink sink() {
    return [this](const std::string& line) {
      std::lock_guard lock(mutex);
      lines.push_back(line);
    };
  }
  std::vector<std::string> all() {
    std::lock_guard lock(mutex);
    return lines;
  }
  std::mutex mutex;
  std::vector<std::string> lines;
};

TEST(RequestLog, EscapesWhatWouldEndTheStringOrTheLine) {
  EXPECT_EQ(jsonEscaped("a\"b\\c"), "a\\\"b\\\\c");
  EXPECT_EQ(jsonEscaped(std::string("x\ny\0z\x7f", 6)), "x\\u000ay\\u0000z\\u007f");
  EXPECT_EQ(jsonEscaped("\xc3\xa9t\xc3\xa9"), "\xc3\xa9t\xc3\xa9");  // UTF-8 kept as it is
  EXPECT_EQ(jsonEscaped("a\xff" "b"), "a\\ufffdb");                // invalid byte replaced
  EXPECT_EQ(jsonEscaped("\xed\xa0\x80"), "\\ufffd\\ufffd\\ufffd");  // a surrogate is invalid
}

TEST(RequestLog, CutsLongTextOnACharacterBoundary) {
  // 3 x "é" is 6 bytes; a cut at 5 must not split the third.
  EXPECT_EQ(jsonEscaped("\xc3\xa9\xc3\xa9\xc3\xa9", 5), "\xc3\xa9\xc3\xa9...(6 bytes)");
  const std::string shown = shownName(std::string(1000, 'n') + "\n");
  EXPECT_EQ(shown, std::string(64, 'n') + "...(1001 bytes)");
  EXPECT_EQ(shownName("a\nb"), "a?b");
  // By default a log string keeps 256 bytes of what the client sent (docs/service.md).
  EXPECT_EQ(jsonEscaped(std::string(256, 'a')), std::string(256, 'a'));
  EXPECT_EQ(jsonEscaped(std::string(300, 'a')), std::string(256, 'a') + "...(300 bytes)");
}

// A reply over the server's message limit is refused by the service, and the log says the
// status the client got (it said 0 while the client saw RESOURCE_EXHAUSTED).
TEST(Hardening, ReplyOverTheMessageLimitIsRefusedAndLoggedAsSent) {
  ServiceLimits limits;
  limits.max_message_bytes = 20000;  // a 65 x 65 x 16 horizon tile is 67600 bytes of angles
  CapturedLog log;
  TestServer s(2, limits, nullptr, testTerrain(), log.sink());
  client::Client c(s.target());
  v1::GetHorizonTileRequest h;
  h.set_terrain("demo");
  v1::HorizonTile ht;
  const grpc::Status st = c.getHorizonTile(h, ht);
  EXPECT_EQ(st.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED) << st.error_message();
  EXPECT_NE(st.error_message().find("message limit"), std::string::npos) << st.error_message();
  const auto lines = log.all();
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_NE(lines[0].find("\"code\":8"), std::string::npos) << lines[0];
}

// A windowed raster damaged while served: DATA_LOSS naming the request, no server path in
// the client's message; the path and GDAL's words in the operator's log line.
TEST(Hardening, DamagedRasterIsDataLossWithoutServerPaths) {
  TerrainSpec spec;
  spec.width = spec.height = 600;
  spec.seed = 3;
  const Heightfield f = generateTerrain(spec);
  const std::string path =
      (fs::temp_directory_path() / ("terralux-hardening-" + std::to_string(getpid()) + ".tif")).string();
  geo::Georeference g;
  g.geotransform = {0, 30, 0, 0, 0, -30};
  geo::writeGeoTiff(path, f.width(), f.height(), {f.heights()}, {"height"}, g);
  TerrainOptions o;
  o.tile_size = 64;
  o.coarse_bytes = 100 << 10;  // levels 0 and 1 read from the raster per tile
  auto terrain = std::make_unique<ServedTerrain>("demo", std::make_shared<const geo::RasterSource>(path), o);
  ASSERT_GT(terrain->firstHeldLevel(), 0);
  GDALSetCacheMax64(0);  // no block from the start-up read may stand in for the file
  CapturedLog log;
  TestServer s(2, {}, nullptr, std::move(terrain), log.sink());
  fs::resize_file(path, fs::file_size(path) / 4);
  client::Client c(s.target());
  v1::GetLightmapRequest req;
  req.set_terrain("demo");
  req.mutable_tile()->set_x(8);
  req.mutable_tile()->set_y(8);
  req.mutable_lighting()->mutable_sun()->set_elevation_deg(30);
  v1::LightmapTile tile;
  const grpc::Status st = c.getLightmap(req, tile);
  fs::remove(path);
  ASSERT_EQ(st.error_code(), grpc::StatusCode::DATA_LOSS) << st.error_message();
  EXPECT_EQ(st.error_message().find(path), std::string::npos) << st.error_message();
  EXPECT_EQ(st.error_message().find(fs::temp_directory_path().string()), std::string::npos);
  const auto lines = log.all();
  ASSERT_FALSE(lines.empty());
  const std::string& line = lines.back();
  const auto id = line.substr(line.find("\"id\":") + 5, line.find("}", line.find("\"id\":")) - line.find("\"id\":") - 5);
  EXPECT_NE(st.error_message().find("request " + id), std::string::npos) << st.error_message() << " / " << line;
  EXPECT_NE(line.find("\"detail\":"), std::string::npos) << line;
  EXPECT_NE(line.find(path), std::string::npos) << line;
}


// The disk cache keyed a windowed tile by its near-field heights only: a raster replaced by
// one that differs only in a far peak, the server restarted on the same folder, and tile
// (0, 0) came back with the old horizons (up to 14.5 degrees off). The key now names what
// the far field reads too.
TEST(Hardening, ReplacedRasterIsNotServedStaleHorizonsFromTheDiskCache) {
  TerrainSpec spec;
  spec.width = spec.height = 600;
  spec.seed = 3;
  const Heightfield before = generateTerrain(spec);
  std::vector<float> peak(before.heights().begin(), before.heights().end());
  for (int r = 480; r < 500; ++r)  // a 6000 m peak some 20 km from tile (0, 0)
    for (int c = 480; c < 500; ++c) peak[static_cast<std::size_t>(r) * 600 + c] += 6000;
  const fs::path dir = fs::temp_directory_path() / ("terralux-stale-" + std::to_string(getpid()));
  fs::create_directories(dir);
  const std::string path = (dir / "t.tif").string();
  geo::Georeference g;
  g.geotransform = {0, 30, 0, 0, 0, -30};
  TerrainOptions o;
  o.tile_size = 64;
  o.coarse_bytes = 100 << 10;  // levels 0 and 1 windowed
  ThreadPool pool(2);
  DiskCache disk(dir / "cache");
  const auto tileHorizons = [&](DiskCache* d) {
    const ServedTerrain t("t", std::make_shared<const geo::RasterSource>(path), o);
    GeometryCache cache(64u << 20, pool, d);
    const auto r = cache.get(t, 0, 0, 0);
    const auto& h = r.geometry->horizons;
    return std::vector<float>(h.plane(0).data(), h.plane(0).data() + h.texels() * h.directions());
  };
  geo::writeGeoTiff(path, 600, 600, {before.heights()}, {"height"}, g);
  const std::vector<float> old = tileHorizons(&disk);  // stored in the disk cache
  geo::writeGeoTiff(path, 600, 600, {peak}, {"height"}, g);
  const std::vector<float> served = tileHorizons(&disk), fresh = tileHorizons(nullptr);
  fs::remove_all(dir);
  ASSERT_EQ(served.size(), fresh.size());
  double stale = 0, off = 0;
  for (std::size_t i = 0; i < fresh.size(); ++i) {
    stale = std::max(stale, std::fabs(double(old[i]) - fresh[i]));
    off = std::max(off, std::fabs(double(served[i]) - fresh[i]));
  }
  std::printf("the peak moves tile (0, 0)'s horizons by up to %.2f degrees; served off by %.2g\n",
              stale * 180 / M_PI, off * 180 / M_PI);
  ASSERT_GT(stale * 180 / M_PI, 1.0) << "the peak must matter for the test to mean anything";
  EXPECT_EQ(off, 0.0) << "horizons of the old raster served from the disk cache";
}

}  // namespace
}  // namespace terralux::service

namespace terralux::service {
namespace {

// ClearCache with `authorization: <header>` (none when empty), as a client would send it.
grpc::StatusCode clearWith(TestServer& s, const std::string& header) {
  auto stub = v1::Terralux::NewStub(grpc::CreateChannel(s.target(), grpc::InsecureChannelCredentials()));
  grpc::ClientContext ctx;
  if (!header.empty()) ctx.AddMetadata("authorization", header);
  v1::ClearCacheResponse r;
  return stub->ClearCache(&ctx, v1::ClearCacheRequest(), &r).error_code();
}

// Only the exact "Bearer <token>" passes: each near miss of it (a suffix, a prefix, one byte
// changed anywhere, another length, the scheme's case, no scheme, nothing) is UNAUTHENTICATED.
TEST(Security, OnlyTheExactTokenPassesNoNearMiss) {
  ServiceLimits limits;
  limits.auth_token = "s3cret-token-0123456789";
  TestServer s(2, limits);
  const std::string t = limits.auth_token;
  EXPECT_EQ(clearWith(s, "Bearer " + t), grpc::StatusCode::OK);
  std::vector<std::string> misses = {"Bearer " + t + "x",  "Bearer " + t + " ", "Bearer " + t.substr(1),
                                     "Bearer " + t.substr(0, t.size() - 1), "Bearer x" + t,
                                     "bearer " + t,  "Bearer  " + t, t, "Bearer ", "Bearer", ""};
  for (std::size_t i = 0; i < t.size(); ++i) {  // one byte changed, at every place
    std::string changed = t;
    changed[i] = static_cast<char>(changed[i] ^ 1);
    misses.push_back("Bearer " + changed);
  }
  for (const std::string& m : misses)
    EXPECT_EQ(clearWith(s, m), grpc::StatusCode::UNAUTHENTICATED) << "'" << m << "'";
}

}  // namespace
}  // namespace terralux::service
