// ChangeFeed (server/service/change_feed.h): the last `history` changes of each terrain are
// held for watchers that come back; one that asks for older ones is told of the gap; a
// subscriber sees every change once, backlog then new ones; closing tells every listener.
#include <gtest/gtest.h>

#include <atomic>
#include <thread>
#include <vector>

#include "client.h"
#include "service/change_feed.h"
#include "test_server.h"

namespace terralux::service {
namespace {

v1::TerrainChange change(const std::string& terrain, std::uint64_t version) {
  v1::TerrainChange c;
  c.set_terrain(terrain);
  c.set_version(version);
  c.add_invalidated()->set_x(static_cast<int>(version));
  return c;
}

// 70 edits (versions 2 to 71) with a history of 64: versions 8 to 71 are held.
TEST(ChangeFeed, HoldsTheLast64AndSaysWhenOlderOnesAreGone) {
  ChangeFeed feed;  // the service's history: 64
  for (std::uint64_t v = 2; v <= 71; ++v) feed.publish(change("a", v));
  feed.publish(change("b", 2));  // another terrain's history is its own
  bool gap = false;
  auto held = feed.after("a", 7, &gap);
  EXPECT_FALSE(gap) << "everything after 7 is held";
  ASSERT_EQ(held.size(), 64u);
  for (std::size_t i = 0; i < held.size(); ++i) EXPECT_EQ(held[i].version(), 8 + i);
  held = feed.after("a", 6, &gap);
  EXPECT_TRUE(gap) << "version 7 is gone";
  EXPECT_EQ(held.size(), 64u);
  held = feed.after("a", 1, &gap);
  EXPECT_TRUE(gap);
  held = feed.after("a", 60, &gap);
  EXPECT_FALSE(gap);
  EXPECT_EQ(held.size(), 11u);
  EXPECT_TRUE(feed.after("a", 71, &gap).empty());
  EXPECT_EQ(feed.after("b", 1, &gap).size(), 1u);
  EXPECT_FALSE(gap);
}

TEST(ChangeFeed, ASubscriberSeesEachChangeOnceAndTheCloseAtTheEnd) {
  ChangeFeed feed(8);
  for (std::uint64_t v = 2; v <= 5; ++v) feed.publish(change("a", v));
  std::vector<std::uint64_t> heard;
  bool closed = false;
  const auto sub = feed.subscribe("a", 3, [&](const std::optional<v1::TerrainChange>& c) {
    if (c) heard.push_back(c->version());
    else closed = true;
  });
  ASSERT_TRUE(sub);
  EXPECT_FALSE(sub->gap);
  ASSERT_EQ(sub->backlog.size(), 2u);  // 4 and 5
  EXPECT_EQ(sub->backlog.front().version(), 4u);
  feed.publish(change("a", 6));
  feed.publish(change("other", 2));
  feed.close();
  EXPECT_EQ(heard, std::vector<std::uint64_t>{6});
  EXPECT_TRUE(closed);
  EXPECT_FALSE(feed.subscribe("a", 0, [](const std::optional<v1::TerrainChange>&) {}));
}

// Through the service: 70 edits, then watchers. From version 10 (held): changes 11 to 71,
// each with its tiles. From version 1 (gone): one message saying every tile may have changed,
// at the newest version. Each then hears the next edit.
TEST(ChangeFeed, AWatchReplaysWhatIsHeldAndAllTilesBeyond) {
  ServiceLimits limits;
  limits.open_mutations = true;
  TestServer s(2, limits, nullptr, testTerrain(128, 32));
  client::Client c(s.target(), std::chrono::seconds(60));
  auto edit = [&] {
    v1::DeformTerrainRequest d;
    d.set_terrain("demo");
    d.set_x0(60);
    d.set_y0(60);
    d.set_width(2);
    d.set_height(2);
    d.set_mode(v1::DEFORM_MODE_ADD);
    d.add_heights(1.0f);
    v1::TerrainChange out;
    ASSERT_TRUE(c.deformTerrain(d, out).ok());
  };
  for (int i = 0; i < 70; ++i) edit();
  ASSERT_EQ(s.terrain().version(), 71u);
  for (const std::uint64_t since : {10u, 1u}) {
    v1::WatchTerrainRequest w;
    w.set_terrain("demo");
    w.set_since_version(since);
    std::vector<v1::TerrainChange> got;
    const std::size_t want = since == 10 ? 62 : 2;  // the replay, then the next edit
    std::atomic<std::size_t> heard{0};
    std::thread next([&] {  // the next edit once the replay is in
      for (int i = 0; i < 2000 && heard + 1 < want; ++i)
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
      edit();
    });
    ASSERT_TRUE(c.watchTerrain(w, [&](const v1::TerrainChange& ch) {
                   got.push_back(ch);
                   ++heard;
                   return got.size() < want;
                 }).ok());
    next.join();
    ASSERT_EQ(got.size(), want) << "since " << since;
    if (since == 10) {
      for (std::size_t i = 0; i + 1 < got.size(); ++i) {
        EXPECT_EQ(got[i].version(), 11 + i);
        EXPECT_FALSE(got[i].all_tiles());
        EXPECT_GT(got[i].invalidated_size(), 0);
      }
    } else {
      EXPECT_TRUE(got[0].all_tiles());
      EXPECT_EQ(got[0].invalidated_size(), 0);
      EXPECT_EQ(got[0].version(), s.terrain().version() - 1);
    }
    EXPECT_EQ(got.back().version(), s.terrain().version());
    EXPECT_FALSE(got.back().all_tiles());
  }
}

}  // namespace
}  // namespace terralux::service
