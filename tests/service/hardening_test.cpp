// The service under hostile input (issue 15): log lines a client cannot forge, messages
// without server paths, replies over the message limit refused as what they are.
#include <gdal.h>
#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <mutex>

#include "client.h"
#include "engine/terrain_generator.h"
#include "geo/raster_io.h"
#include "geo/raster_source.h"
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

}  // namespace
}  // namespace terralux::service
