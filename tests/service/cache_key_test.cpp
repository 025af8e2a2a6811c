// Every input of a horizon cache key, varied alone, changes the key (disk_cache.h: "everything
// the result depends on"); and servers over one --cache-dir whose terrains differ only in
// one input never serve each other's horizons.
#include <cpl_conv.h>
#include <gtest/gtest.h>
#include <ogr_spatialref.h>
#include <unistd.h>

#include <filesystem>
#include <functional>
#include <set>
#include <string>
#include <vector>

#include "client.h"
#include "engine/terrain_generator.h"
#include "geo/raster_io.h"
#include "service/disk_cache.h"
#include "test_server.h"

namespace terralux::service {
namespace {

struct KeyInputs {
  std::string terrain = "t";
  int level = 0;
  Heightfield field = Heightfield(12, 10, 30, 30, std::vector<float>(120, 100.0f));
  HorizonOptions options = [] {
    HorizonOptions o;
    o.curvature = true;  // so that the refraction and the earth's radius count
    return o;
  }();
  std::string method = "sweep";
  std::uint64_t context = 7;
  std::string key() const {
    return horizonKey(terrain, level, field, options, method, context);
  }
};

TEST(CacheKey, EveryInputVariedAloneChangesTheKey) {
  const KeyInputs base;
  struct Change {
    const char* what;
    std::function<void(KeyInputs&)> apply;
  };
  auto fieldOf = [](int w, int h, double dx, double dy, float z0) {
    std::vector<float> v(static_cast<std::size_t>(w) * h, 100.0f);
    v[0] = z0;
    return Heightfield(w, h, dx, dy, std::move(v));
  };
  const std::vector<Change> changes = {
      {"terrain name", [](KeyInputs& k) { k.terrain.push_back('2'); }},
      {"level", [](KeyInputs& k) { k.level = 1; }},
      {"one height", [&](KeyInputs& k) { k.field = fieldOf(12, 10, 30, 30, 101.0f); }},
      {"one void", [](KeyInputs& k) {
         std::vector<float> v(120, 100.0f);
         v[5] = NAN;
         k.field = Heightfield(12, 10, 30, 30, std::move(v));
       }},
      {"cell size east-west", [&](KeyInputs& k) { k.field = fieldOf(12, 10, 31, 30, 100.0f); }},
      {"cell size north-south", [&](KeyInputs& k) { k.field = fieldOf(12, 10, 30, 31, 100.0f); }},
      {"shape, same samples", [&](KeyInputs& k) { k.field = fieldOf(10, 12, 30, 30, 100.0f); }},
      {"directions", [](KeyInputs& k) { k.options.directions = 32; }},
      {"max distance", [](KeyInputs& k) { k.options.max_distance = 5000; }},
      {"curvature", [](KeyInputs& k) { k.options.curvature = false; }},
      {"refraction", [](KeyInputs& k) { k.options.refraction = 0.2; }},
      {"earth radius", [](KeyInputs& k) { k.options.earth_radius = 6378137; }},
      {"reference step", [](KeyInputs& k) { k.options.reference_step = 0.5; }},
      {"scan cells", [](KeyInputs& k) { k.options.scan_cells = 64; }},
      {"seed azimuth 0", [](KeyInputs& k) { k.options.seed_far_azimuths[0] = 80; }},
      {"seed azimuth 1", [](KeyInputs& k) { k.options.seed_far_azimuths[1] = 260; }},
      {"azimuth offset (convergence)", [](KeyInputs& k) { k.options.azimuth_offset = 0.01; }},
      {"method", [](KeyInputs& k) { k.method = "reference"; }},
      {"context (far field, wrap, geodesics)", [](KeyInputs& k) { k.context = 8; }},
  };
  std::set<std::string> keys = {base.key()};
  for (const Change& c : changes) {
    KeyInputs k = base;
    c.apply(k);
    EXPECT_NE(k.key(), base.key()) << c.what << " is not in the key";
    keys.insert(k.key());
  }
  EXPECT_EQ(keys.size(), changes.size() + 1) << "two changes gave one key";
  EXPECT_EQ(KeyInputs{}.key(), base.key()) << "the key is not a function of its inputs";
}

// Two in-memory terrains of one name and the same heights over one cache folder, differing in
// one thing the horizons depend on: the second server computes its own level, never loads the
// first's file.
TEST(CacheKey, ServersSharingACacheFolderNeverServeEachOthersHorizons) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                    ("terralux-cache-key-" + std::to_string(getpid()));
  TerrainSpec spec;
  spec.width = spec.height = 96;
  spec.seed = 3;
  const Heightfield heights = generateTerrain(spec);
  auto served = [&](double dx, int directions, const std::string& wkt,
                    const std::array<double, 6>& gt) {
    geo::Terrain t;
    t.field = Heightfield(heights.width(), heights.height(), dx, dx,
                          std::vector<float>(heights.heights().begin(), heights.heights().end()));
    t.georef.wkt = wkt;
    t.georef.geotransform = gt;
    TerrainOptions o;
    o.tile_size = 32;
    o.directions = directions;
    return std::make_unique<ServedTerrain>("demo", std::move(t), o);
  };
  // UTM 11N at its central meridian (no convergence) and near the zone's edge at 64 N.
  const std::string utm = [] {
    geo::Georeference g;
    OGRSpatialReference srs;
    srs.importFromEPSG(32611);
    char* wkt = nullptr;
    srs.exportToWkt(&wkt);
    g.wkt = wkt;
    CPLFree(wkt);
    return g.wkt;
  }();
  const std::array<double, 6> centre = {500000, 30, 0, 4000000, 0, -30};
  const std::array<double, 6> edge = {230000, 30, 0, 7100000, 0, -30};
  struct Variant {
    const char* what;
    std::function<std::unique_ptr<ServedTerrain>()> make;
  };
  const std::vector<Variant> variants = {
      {"cell size", [&] { return served(31, 16, "", {0, 31, 0, 0, 0, -31}); }},
      {"directions", [&] { return served(30, 8, "", {0, 30, 0, 0, 0, -30}); }},
      {"convergence", [&] { return served(30, 16, utm, edge); }},
  };
  for (const Variant& v : variants) {
    std::filesystem::remove_all(dir);
    DiskCache disk(dir);
    auto first = [&]() -> std::unique_ptr<ServedTerrain> {
      return std::string(v.what) == "convergence" ? served(30, 16, utm, centre)
                                                  : served(30, 16, "", {0, 30, 0, 0, 0, -30});
    }();
    TestServer a(2, {}, &disk, std::move(first));
    ASSERT_TRUE(a.cache.get(a.terrain(), 0, 0, 0).geometry);
    ASSERT_EQ(a.cache.horizonCounts().computed, 1) << v.what;
    TestServer b(2, {}, &disk, v.make());
    ASSERT_TRUE(b.cache.get(b.terrain(), 0, 0, 0).geometry);
    EXPECT_EQ(b.cache.horizonCounts().loaded, 0) << v.what << ": served the other's horizons";
    EXPECT_EQ(b.cache.horizonCounts().computed, 1) << v.what;
    // And the same terrain again is read from the folder (the check can see a hit).
    TestServer c(2, {}, &disk, v.make());
    ASSERT_TRUE(c.cache.get(c.terrain(), 0, 0, 0).geometry);
    EXPECT_EQ(c.cache.horizonCounts().loaded, 1) << v.what;
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace terralux::service
