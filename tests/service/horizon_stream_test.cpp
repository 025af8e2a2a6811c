// StreamHorizonTiles: a view's tiles (levels mixed) in one call, each equal to what
// GetHorizonTile and GetElevationTile give for it (those are checked against the engine in
// service_test.cpp), each once; bad lists refused before any work.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <map>
#include <optional>
#include <thread>
#include <tuple>

#include "client.h"
#include "test_server.h"

namespace terralux::service {
namespace {

v1::TileId tileId(int level, int x, int y) {
  v1::TileId t;
  t.set_level(level);
  t.set_x(x);
  t.set_y(y);
  return t;
}

// Edits come in while views stream their horizons with heights: every reply's heights are of
// the version its horizons are (they used to mix: 14 of 1596 replies during 8 edits had
// horizons of version v and heights of v + 1).
TEST(HorizonStream, HorizonsAndHeightsOfAReplyAreOfOneVersionWhileEditsComeIn) {
  ServiceLimits limits;
  limits.open_mutations = true;
  TestServer s(2, limits, nullptr, testTerrain(200, 64), [](const std::string&) {});
  client::Client c(s.target());
  v1::StreamHorizonTilesRequest req;
  req.set_terrain("demo");
  req.set_with_elevation(true);
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 4; ++x) *req.add_tiles() = tileId(0, x, y);
  // The height at (100, 100), inside the edited square, in tile (1, 1) (samples 64 to 128):
  // the original at odd versions, 30 m higher at even ones (the edits add +30, -30, ...).
  auto centre = [](const v1::HorizonTile& h) -> std::optional<float> {
    const v1::ElevationTile& e = h.elevation();
    if (e.tile().x() != 1 || e.tile().y() != 1 || e.width() < 40) return std::nullopt;
    return e.heights(36 * e.width() + 36);
  };
  std::optional<float> original;
  ASSERT_TRUE(c.streamHorizonTiles(req, [&](const v1::HorizonTile& h) {
                 if (!original) original = centre(h);
                 return true;
               }).ok());
  ASSERT_TRUE(original.has_value());
  std::atomic<bool> streaming{true};
  std::atomic<int> edits{0};
  std::thread editor([&] {
    client::Client e(s.target());
    while (streaming) {
      v1::DeformTerrainRequest d;
      d.set_terrain("demo");
      d.set_x0(90);
      d.set_y0(90);
      d.set_width(20);
      d.set_height(20);
      d.set_mode(v1::DEFORM_MODE_ADD);
      for (int i = 0; i < 400; ++i) d.add_heights(edits % 2 ? -30.0f : 30.0f);
      v1::TerrainChange change;
      if (e.deformTerrain(d, change).ok()) ++edits;
    }
  });
  int replies = 0, mixed = 0, newer = 0, wrongHeights = 0;
  for (int round = 0; round < 120 && (edits < 40 || round < 20); ++round) {
    const grpc::Status st = c.streamHorizonTiles(req, [&](const v1::HorizonTile& h) {
      ++replies;
      mixed += h.elevation().terrain_version() != h.terrain_version();
      newer += h.terrain_version() > 1;
      // Heights as they were at the version the reply names, not a later one's.
      if (const auto z = centre(h))
        wrongHeights += std::fabs(*z - (*original + (h.terrain_version() % 2 == 0 ? 30 : 0))) > 0.01;
      return true;
    });
    ASSERT_TRUE(st.ok()) << st.error_message();
  }
  streaming = false;
  editor.join();
  std::printf("  %d replies during %d edits: %d of a later version than the first, %d mixed\n",
              replies, edits.load(), newer, mixed);
  EXPECT_GE(edits.load(), 20) << "the edits did not come in while streaming";
  EXPECT_GT(newer, 0);
  EXPECT_EQ(mixed, 0);
  EXPECT_EQ(wrongHeights, 0);
}

TEST(HorizonStream, EveryTileOnceEqualToTheUnaryCalls) {
  TestServer s;  // 200 x 200 demo terrain, tiles of 64: 4 x 4 at level 0, 2 x 2 at level 1
  client::Client c(s.target());
  v1::StreamHorizonTilesRequest req;
  req.set_terrain("demo");
  req.set_half_float(true);
  req.set_with_elevation(true);
  for (const auto& [l, x, y] : {std::tuple{0, 1, 1}, {0, 3, 0}, {1, 0, 1}, {1, 1, 1}, {2, 0, 0}})
    *req.add_tiles() = tileId(l, x, y);
  std::map<std::tuple<int, int, int>, v1::HorizonTile> got;
  const long callsBefore = c.calls();
  const grpc::Status st = c.streamHorizonTiles(req, [&](const v1::HorizonTile& h) {
    const auto key = std::make_tuple(h.tile().level(), h.tile().x(), h.tile().y());
    EXPECT_FALSE(got.count(key)) << "tile sent twice";
    got[key] = h;
    return true;
  });
  ASSERT_TRUE(st.ok()) << st.error_message();
  EXPECT_EQ(c.calls() - callsBefore, 1);
  ASSERT_EQ(got.size(), static_cast<std::size_t>(req.tiles_size()));
  for (const v1::TileId& id : req.tiles()) {
    SCOPED_TRACE(std::to_string(id.level()) + "/" + std::to_string(id.x()) + "," +
                 std::to_string(id.y()));
    const v1::HorizonTile& h = got.at({id.level(), id.x(), id.y()});
    v1::GetHorizonTileRequest one;
    one.set_terrain("demo");
    *one.mutable_tile() = id;
    one.set_half_float(true);
    v1::HorizonTile unary;
    ASSERT_TRUE(c.getHorizonTile(one, unary).ok());
    EXPECT_EQ(h.width(), unary.width());
    EXPECT_EQ(h.height(), unary.height());
    EXPECT_EQ(h.directions(), unary.directions());
    EXPECT_TRUE(h.angles() == unary.angles());
    EXPECT_TRUE(h.normals() == unary.normals());
    v1::GetElevationTileRequest er;
    er.set_terrain("demo");
    *er.mutable_tile() = id;
    v1::ElevationTile e;
    ASSERT_TRUE(c.getElevationTile(er, e).ok());
    ASSERT_EQ(h.elevation().heights_size(), e.heights_size());
    EXPECT_GT(e.heights_size(), 0);
    for (int i = 0; i < e.heights_size(); ++i)
      ASSERT_EQ(h.elevation().heights(i), e.heights(i)) << "height " << i;
    EXPECT_EQ(h.elevation().width(), h.width());
  }
  // Without with_elevation, no heights travel.
  req.set_with_elevation(false);
  req.clear_tiles();
  *req.add_tiles() = tileId(0, 0, 0);
  int n = 0;
  ASSERT_TRUE(c.streamHorizonTiles(req, [&](const v1::HorizonTile& h) {
                 ++n;
                 EXPECT_FALSE(h.has_elevation());
                 return true;
               }).ok());
  EXPECT_EQ(n, 1);
}

// Each encoding of the stream (bytes and half floats, with and without heights) is the unary
// reply of the same encoding, byte for byte; and the byte encoding is the half floats'
// angles rounded as the proto says, round((angle_deg + 90) 255 / 180), from the half floats
// decoded here (IEEE binary16 by its definition).
TEST(HorizonStream, EveryEncodingEqualsTheUnaryReply) {
  TestServer s;
  client::Client c(s.target());
  std::map<bool, std::string> anglesOf;
  for (const bool half : {false, true})
    for (const bool elevation : {false, true}) {
      v1::StreamHorizonTilesRequest req;
      req.set_terrain("demo");
      req.set_half_float(half);
      req.set_with_elevation(elevation);
      *req.add_tiles() = tileId(0, 2, 1);
      v1::HorizonTile streamed;
      ASSERT_TRUE(c.streamHorizonTiles(req, [&](const v1::HorizonTile& h) {
                     streamed = h;
                     return true;
                   }).ok());
      v1::GetHorizonTileRequest one;
      one.set_terrain("demo");
      *one.mutable_tile() = tileId(0, 2, 1);
      one.set_half_float(half);
      v1::HorizonTile unary;
      ASSERT_TRUE(c.getHorizonTile(one, unary).ok());
      EXPECT_EQ(streamed.angles(), unary.angles()) << "half " << half << ", heights " << elevation;
      EXPECT_EQ(streamed.normals(), unary.normals());
      EXPECT_EQ(streamed.has_elevation(), elevation);
      const std::size_t n = static_cast<std::size_t>(unary.width()) * unary.height() * unary.directions();
      EXPECT_EQ(unary.angles().size(), n * (half ? 2 : 1));
      anglesOf[half] = unary.angles();
    }
  const std::string& bytes = anglesOf[false];
  const std::string& halves = anglesOf[true];
  int off = 0;
  for (std::size_t i = 0; i < bytes.size(); ++i) {
    std::uint16_t bits;
    std::memcpy(&bits, &halves[2 * i], 2);
    const double deg = fromHalf(bits) * 180 / M_PI;
    const double q = std::clamp(std::round((deg + 90) * 255 / 180), 0.0, 255.0);
    // The byte rounds the float angle, the half float rounds it too: one step apart at most
    // where the two roundings fall either side of a boundary.
    off += std::abs(static_cast<int>(static_cast<std::uint8_t>(bytes[i])) - static_cast<int>(q)) > 1;
  }
  EXPECT_EQ(off, 0);
}

TEST(HorizonStream, BadListsAreRefusedNamingTheProblem) {
  ServiceLimits limits;
  limits.max_stream_tiles = 4;
  TestServer s(2, limits);
  client::Client c(s.target());
  auto refused = [&](const v1::StreamHorizonTilesRequest& r, grpc::StatusCode code,
                     const std::string& words) {
    int n = 0;
    const grpc::Status st = c.streamHorizonTiles(r, [&](const v1::HorizonTile&) {
      ++n;
      return true;
    });
    EXPECT_EQ(st.error_code(), code) << st.error_message();
    EXPECT_NE(st.error_message().find(words), std::string::npos) << st.error_message();
    EXPECT_EQ(n, 0);
  };
  v1::StreamHorizonTilesRequest r;
  r.set_terrain("demo");
  refused(r, grpc::StatusCode::INVALID_ARGUMENT, "empty");
  *r.add_tiles() = tileId(0, 1, 1);
  *r.add_tiles() = tileId(0, 1, 1);
  refused(r, grpc::StatusCode::INVALID_ARGUMENT, "twice");
  r.mutable_tiles(1)->set_x(9);
  refused(r, grpc::StatusCode::INVALID_ARGUMENT, "out of range");
  r.clear_tiles();
  for (int x = 0; x < 4; ++x) *r.add_tiles() = tileId(0, x, 0);
  *r.add_tiles() = tileId(0, 0, 1);
  refused(r, grpc::StatusCode::RESOURCE_EXHAUSTED, "over the limit of 4");
  r.set_terrain("nope");
  r.clear_tiles();
  *r.add_tiles() = tileId(0, 0, 0);
  refused(r, grpc::StatusCode::NOT_FOUND, "unknown terrain");
}

}  // namespace
}  // namespace terralux::service
