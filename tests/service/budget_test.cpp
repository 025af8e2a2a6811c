// Bounded cost: tolerances below what the directions can give are clamped, so they
// share one plan and one geometry however many arrive; the disk cache keeps within its byte
// budget, least recently used files out first.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <set>

#include "client.h"
#include "test_server.h"

namespace terralux::service {
namespace {

v1::LightmapTile tileAt(TestServer& s, double tolerance) {
  client::Client c(s.target());
  v1::GetLightmapRequest r;
  r.set_terrain("demo");
  r.mutable_tile()->set_x(1);
  r.mutable_tile()->set_y(2);
  *r.mutable_lighting() = lighting(250, 40);
  r.mutable_lighting()->set_horizon_tolerance_deg(tolerance);
  v1::LightmapTile out;
  const grpc::Status st = c.getLightmap(r, out);
  EXPECT_TRUE(st.ok()) << tolerance << ": " << st.error_message();
  return out;
}

// Below 0.025 degrees (the sweep's own error per direction) times the margin 1.15, no count
// of directions meets a tolerance on any tile (adaptive.h): each of these must be clamped.
// Alternated with ordinary requests, they cost one pilot per tile of the level and one
// 128-direction geometry, once.
TEST(Budget, TinyTolerancesShareOneClampedPlanAndGeometry) {
  TestServer s;
  const double tiny[] = {0.001, 0.002, 1e-6, 0.02, 0.0015, 0.028};
  const double floor = 0.025 * 1.15;
  auto round = [&](double t) {
    const v1::TileQuality fixed = tileAt(s, 0).quality();
    EXPECT_FALSE(fixed.adaptive());
    EXPECT_EQ(fixed.tolerance_clamped_deg(), 0);
    const v1::TileQuality ordinary = tileAt(s, 1.0).quality();
    EXPECT_EQ(ordinary.tolerance_clamped_deg(), 0);  // met: nothing clamped
    EXPECT_LT(ordinary.directions(), 128);
    return tileAt(s, t).quality();
  };
  const v1::TileQuality first = round(tiny[0]);
  const int geometries = s.cache.computations(), pilots = s.cache.pilots();
  EXPECT_LE(geometries, 3);  // 16 fixed, the 1-degree plan's, the clamped one
  EXPECT_EQ(pilots, s.terrain().tilesX(0) * s.terrain().tilesY(0));
  for (int pass = 0; pass < 2; ++pass)
    for (const double t : tiny) {
      const v1::TileQuality q = round(t);
      EXPECT_TRUE(q.adaptive());
      EXPECT_EQ(q.directions(), 128) << t;
      EXPECT_GE(q.tolerance_clamped_deg(), floor) << t;
      EXPECT_GT(q.tolerance_clamped_deg(), t);
      EXPECT_EQ(q.tolerance_clamped_deg(), first.tolerance_clamped_deg()) << t;
      EXPECT_EQ(q.estimate_deg(), first.estimate_deg()) << t;
    }
  EXPECT_EQ(s.cache.computations(), geometries);
  EXPECT_EQ(s.cache.pilots(), pilots);
}

// A level whose 128-direction geometry would not fit beside its fixed one in the memory
// budget gets the most directions that do: else alternating requests evict each other and
// every tiny tolerance sweeps the level again. 200^2 texels, 6 bytes per direction and 18
// more each (horizons, sky indices, normal, sky view, flags): within half of 16 MiB, 28.
TEST(Budget, ALevelPlanFitsTheMemoryBudget) {
  ThreadPool compute(2);
  GeometryCache cache(16u << 20, compute);
  const auto terrain = testTerrain();
  int most = 0;
  for (int d : kPlanDirections)
    if (200 * 200 * (6 * d + 18) <= (8 << 20)) most = d;
  ASSERT_EQ(most, 28);
  for (int pass = 0; pass < 3; ++pass)
    for (const double t : {0.001, 0.0001, 0.02}) {
      EXPECT_TRUE(cache.get(*terrain, 0, 1, 2).geometry);  // an ordinary request
      const TilePlan p = cache.plan(*terrain, 0, 1, 2, t);
      EXPECT_EQ(p.directions, most) << t;
      EXPECT_NEAR(p.clamped_deg, std::hypot(p.e16_deg * std::pow(16.0 / most, 1.22), 0.025) * 1.15,
                  1e-9) << t;
      EXPECT_TRUE(cache.get(*terrain, 0, 1, 2, PlannedDirections{p.directions}).geometry);
    }
  EXPECT_EQ(cache.computations(), 2);  // the fixed level and the clamped one, once each
  EXPECT_LE(cache.bytes(), std::size_t{16} << 20);
}

HorizonField horizonsOf(int directions, int size, float value) {
  HorizonField h(directions, size, size);
  for (int k = 0; k < directions; ++k) std::fill(h.plane(k).begin(), h.plane(k).end(), value);
  return h;
}

struct TempDir {
  std::filesystem::path path = std::filesystem::temp_directory_path() /
                               ("terralux-budget-" + std::to_string(::getpid()));
  TempDir() { std::filesystem::remove_all(path); }
  ~TempDir() { std::filesystem::remove_all(path); }
};

// Eight directions of 64 x 64 floats: 131 kB a file, 6 of them over a 400 kB budget.
TEST(Budget, DiskCacheKeepsWithinItsBudgetMostRecentlyUsedLast) {
  TempDir dir;
  constexpr int kDirections = 8, kSize = 64;
  const HorizonField h = horizonsOf(kDirections, kSize, 0.25f);
  DiskCache disk(dir.path, 400'000);
  disk.store("a", h);
  const std::uintmax_t entry = std::filesystem::file_size(disk.pathFor("a"));
  EXPECT_GT(entry, kDirections * kSize * kSize * sizeof(float));
  disk.store("b", h);
  disk.store("c", h);
  ASSERT_TRUE(disk.load("a", kDirections, kSize, kSize));  // a used again: b is the oldest
  for (const char* key : {"d", "e", "f"}) {
    disk.store(key, h);
    EXPECT_LE(disk.bytesOnDisk(), 400'000u) << key;
    if (key[0] == 'd') {  // b went first, not a
      EXPECT_TRUE(std::filesystem::exists(disk.pathFor("a")));
      EXPECT_FALSE(std::filesystem::exists(disk.pathFor("b")));
    }
  }
  // Three fit in 400 kB: the last three stored (a, used after b and c, went after them).
  std::set<std::string> kept;
  for (const char* key : {"a", "b", "c", "d", "e", "f"})
    if (std::filesystem::exists(disk.pathFor(key))) kept.insert(key);
  EXPECT_EQ(kept, (std::set<std::string>{"d", "e", "f"}));
  EXPECT_EQ(disk.evictions(), 3);
  const auto loaded = disk.load("f", kDirections, kSize, kSize);
  ASSERT_TRUE(loaded);
  EXPECT_EQ(loaded->plane(3)[100], 0.25f);
  EXPECT_EQ(disk.corruptFiles(), 0);
}

// Most recently used survives: a file loaded just before the store that takes the folder
// over the budget is kept, older untouched ones go.
TEST(Budget, DiskCacheEvictsTheLeastRecentlyUsed) {
  TempDir dir;
  const HorizonField h = horizonsOf(8, 64, 0.5f);
  DiskCache disk(dir.path, 300'000);  // two files
  disk.store("old", h);
  disk.store("used", h);
  ASSERT_TRUE(disk.load("old", 8, 64, 64));
  disk.store("new", h);
  EXPECT_TRUE(std::filesystem::exists(disk.pathFor("old")));
  EXPECT_FALSE(std::filesystem::exists(disk.pathFor("used")));
  EXPECT_TRUE(std::filesystem::exists(disk.pathFor("new")));
}

// Replicas share the folder: a file another process removed is a miss, not an error, and a
// file it wrote counts against the budget.
TEST(Budget, DiskCacheToleratesFilesVanishingAndCountsOthersFiles) {
  TempDir dir;
  const HorizonField h = horizonsOf(8, 64, 0.5f);
  DiskCache disk(dir.path, 300'000), replica(dir.path, 300'000);
  disk.store("mine", h);
  replica.store("theirs", h);
  std::filesystem::remove(disk.pathFor("mine"));  // the other replica evicted it
  EXPECT_FALSE(disk.load("mine", 8, 64, 64));
  EXPECT_EQ(disk.corruptFiles(), 0);
  disk.store("mine", h);
  disk.store("more", h);
  EXPECT_LE(disk.bytesOnDisk(), 300'000u);
  EXPECT_FALSE(std::filesystem::exists(disk.pathFor("theirs")));  // the oldest, whoever wrote it
  EXPECT_TRUE(disk.load("more", 8, 64, 64));
}

// An entry larger than the whole budget is not stored: kept, it alone would hold the folder
// over its bound (and evict everything else on the way).
TEST(Budget, DiskCacheDoesNotStoreAnEntryOverItsBudget) {
  TempDir dir;
  DiskCache disk(dir.path, 300'000);
  disk.store("small", horizonsOf(8, 64, 0.5f));  // 131 kB
  disk.store("huge", horizonsOf(8, 128, 0.5f));  // 524 kB
  EXPECT_FALSE(std::filesystem::exists(disk.pathFor("huge")));
  EXPECT_FALSE(disk.load("huge", 8, 128, 128));
  EXPECT_TRUE(disk.load("small", 8, 64, 64));  // nothing evicted for it
  EXPECT_LE(disk.bytesOnDisk(), 300'000u);
  EXPECT_EQ(disk.oversized(), 1);
  EXPECT_EQ(disk.evictions(), 0);
}

// 0: no bound, as before the budget.
TEST(Budget, DiskCacheWithoutBudgetKeepsEverything) {
  TempDir dir;
  const HorizonField h = horizonsOf(8, 64, 0.5f);
  DiskCache disk(dir.path);
  for (const char* key : {"a", "b", "c", "d"}) disk.store(key, h);
  for (const char* key : {"a", "b", "c", "d"})
    EXPECT_TRUE(std::filesystem::exists(disk.pathFor(key))) << key;
  EXPECT_EQ(disk.evictions(), 0);
}

}  // namespace
}  // namespace terralux::service
