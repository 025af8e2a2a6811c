// The GPU relight (client/render/gpu_relight) against the server's lightmaps: the demo terrain
// relit in a GLSL 3.3 pass from GetHorizonTile and GetSkyTable, read back from the render
// target that holds the lighting alone, equals GetLightmap's irradiance for the same sun and
// sky. An in-process server; headless EGL (llvmpipe here).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <span>
#include <tuple>

#include "client.h"
#include "dem_path.h"
#include "gl_context.h"
#include "engine/terrain_generator.h"
#include "gpu_relight.h"
#include "service/test_server.h"
#include "sky_states.h"

namespace terralux::render {
namespace {

using service::TestServer;

struct Case {
  double azimuth, elevation;
  bool sun = true, sky = true, shadows = true;
  v1::Interreflection bounce = v1::INTERREFLECTION_NEIGHBOURHOOD;
  const char* name;
};

struct Error {
  double relativeRms = 0, p99 = 0;
  long voids = 0, voidMismatches = 0;  // values the server gave as NaN; of them, not black here
  double nearVoid = 0;  // relative RMS over the texels within 16 of a void
};

// Relative RMS of the difference over all texels and channels, and the 99th percentile of
// the per-value relative difference, dark values (under 1 % of the mean) compared as if
// they were 1 % of the mean: a black shadow with the sky off is not a division by zero.
Error compare(const std::vector<float>& gpu, const std::vector<float>& server) {
  double num = 0, den = 0, mean = 0;
  std::size_t valid = 0;
  for (float s : server)
    if (std::isfinite(s)) mean += s, ++valid;
  mean /= std::max<std::size_t>(valid, 1);
  std::vector<double> rel;
  Error e;
  for (std::size_t i = 0; i < server.size(); ++i) {
    // A void: NaN from the server, black from the GPU (nothing else on either side).
    if (!std::isfinite(server[i])) {
      e.voids += 1;
      e.voidMismatches += gpu[i] != 0;
      continue;
    }
    const double d = gpu[i] - server[i];
    num += d * d;
    den += static_cast<double>(server[i]) * server[i];
    rel.push_back(std::fabs(d) / std::max<double>(std::fabs(server[i]), 0.01 * mean));
  }
  e.relativeRms = den > 0 ? std::sqrt(num / den) : std::sqrt(num);
  std::sort(rel.begin(), rel.end());
  e.p99 = rel.empty() ? 0 : rel[static_cast<std::size_t>(0.99 * (rel.size() - 1))];
  return e;
}

// One terrain served in process, every level-0 tile's horizons on the GPU.
class Scene {
 public:
  explicit Scene(std::unique_ptr<service::ServedTerrain> terrain)
      : name(terrain->name()), server(2, {}, nullptr, std::move(terrain)),
        client(server.target()) {
    ctx = makeHeadlessContext(64, 64, GlProfile::kCore33);
    gpu = std::make_unique<GpuRelight>();
    v1::TerrainInfo info;
    EXPECT_TRUE(client.getTerrain(name, info).ok());
    for (int y = 0; y < info.tiles_y(); ++y)
      for (int x = 0; x < info.tiles_x(); ++x) {
        v1::GetHorizonTileRequest r;
        r.set_terrain(name);
        r.mutable_tile()->set_x(x);
        r.mutable_tile()->set_y(y);
        r.set_half_float(true);
        v1::HorizonTile h;
        EXPECT_TRUE(client.getHorizonTile(r, h).ok());
        horizonBytes += h.ByteSizeLong();
        HorizonData d;
        d.width = h.width();
        d.height = h.height();
        d.directions = h.directions();
        d.angles.resize(h.angles().size() / 2);
        std::memcpy(d.angles.data(), h.angles().data(), h.angles().size());
        d.normals.resize(h.normals().size() / 4);
        std::memcpy(d.normals.data(), h.normals().data(), h.normals().size());
        gpu->setTile({0, x, y}, d);
        tiles.push_back({0, x, y});
      }
  }

  // The GPU's and the server's lighting of every tile for one case, compared. With `steps`,
  // the sky table is a series of that many steps from the case's azimuth to `azimuthEnd`, and
  // the GPU lights at `between`, a position inside it, where the server lights exactly.
  Error run(const Case& c, int steps = 0, double azimuthEnd = 0, double between = 0) {
    v1::LightingParameters l;
    l.mutable_sun()->set_azimuth_deg(c.azimuth);
    l.mutable_sun()->set_elevation_deg(c.elevation);
    l.set_interreflection(c.bounce);
    // The table with every light on: the switches are the shader's, as in the viewer.
    v1::GetSkyTableRequest sr;
    sr.set_terrain(name);
    *sr.mutable_lighting() = l;
    sr.set_steps(steps);
    sr.set_azimuth_end_deg(azimuthEnd);
    v1::SkyTable table;
    EXPECT_TRUE(client.getSkyTable(sr, table).ok());
    skyBytes = table.ByteSizeLong();
    const SkyStates states(table);
    gpu->setState(states.at(steps ? between : c.azimuth));
    if (steps) l.mutable_sun()->set_azimuth_deg(between);
    RelightSwitches sw;
    sw.sun = c.sun;
    sw.sky = c.sky;
    sw.shadows = c.shadows;
    sw.interreflection = static_cast<RelightSwitches::Bounce>(table.interreflection());
    gpu->relight(sw);
    l.set_disable_sun(!c.sun);
    l.set_disable_sky(!c.sky);
    l.set_disable_shadows(!c.shadows);
    l.set_encoding(v1::ENCODING_RGB_FLOAT);
    l.set_sun_horizon(v1::SUN_HORIZON_INTERPOLATED);  // as the GPU relight takes it
    std::vector<float> all, allServer, nearVoid, nearVoidServer;
    for (const TileKey& k : tiles) {
      v1::GetLightmapRequest lr;
      lr.set_terrain(name);
      lr.mutable_tile()->set_x(k.x);
      lr.mutable_tile()->set_y(k.y);
      *lr.mutable_lighting() = l;
      v1::LightmapTile tile;
      EXPECT_TRUE(client.getLightmap(lr, tile).ok());
      lightmapBytes += tile.ByteSizeLong();
      const std::vector<float> s = client::decodeRgb(tile), g = gpu->readLighting(k);
      EXPECT_EQ(s.size(), g.size());
      all.insert(all.end(), g.begin(), g.end());
      allServer.insert(allServer.end(), s.begin(), s.end());
      // Texels within 16 of a void (the bounce's window reaches them): their own comparison.
      const int w = tile.width(), h = tile.height();
      for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
          bool near = false;
          for (int yy = std::max(0, y - 16); yy <= std::min(h - 1, y + 16) && !near; ++yy)
            for (int xx = std::max(0, x - 16); xx <= std::min(w - 1, x + 16) && !near; ++xx)
              near = !std::isfinite(s[(std::size_t(yy) * w + xx) * 3]);
          const std::size_t i = (std::size_t(y) * w + x) * 3;
          if (!near || !std::isfinite(s[i])) continue;
          for (int ch = 0; ch < 3; ++ch) nearVoid.push_back(g[i + ch]), nearVoidServer.push_back(s[i + ch]);
        }
    }
    Error e = compare(all, allServer);
    if (!nearVoid.empty()) e.nearVoid = compare(nearVoid, nearVoidServer).relativeRms;
    std::printf("%-28s sun %5.1f,%4.1f: relative RMS %.4f %%, p99 %.3f %%%s\n", c.name,
                steps ? between : c.azimuth, c.elevation, 100 * e.relativeRms, 100 * e.p99,
                e.voids ? (", " + std::to_string(e.voids) + " void values, near them RMS " +
                           std::to_string(100 * e.nearVoid) + " %").c_str()
                        : "");
    return e;
  }

  std::string name;
  TestServer server;
  client::Client client;
  std::unique_ptr<GlContext> ctx;
  std::unique_ptr<GpuRelight> gpu;
  std::vector<TileKey> tiles;
  std::size_t horizonBytes = 0, lightmapBytes = 0;  // on the wire, all tiles
  std::size_t skyBytes = 0;                         // one state's sky table
};

// Three suns, one grazing at 5 degrees (the first `suns` of them); with every light, then
// each switched off in turn, and each interreflection form.
void matchesAtThreeSunsAndEachSwitch(Scene& scene, int suns = 3) {
  const std::pair<double, double> all[3] = {{80.0, 5.0}, {135.0, 30.0}, {250.0, 60.0}};
  for (const auto& [az, el] : std::span(all, static_cast<std::size_t>(suns))) {
    const std::vector<Case> cases = {
        {az, el, true, true, true, v1::INTERREFLECTION_NEIGHBOURHOOD, "all lights"},
        {az, el, false, true, true, v1::INTERREFLECTION_NEIGHBOURHOOD, "sun off"},
        {az, el, true, false, true, v1::INTERREFLECTION_NEIGHBOURHOOD, "sky off"},
        {az, el, true, true, false, v1::INTERREFLECTION_NEIGHBOURHOOD, "shadows off"},
        {az, el, true, true, true, v1::INTERREFLECTION_NONE, "interreflection off"},
        {az, el, true, true, true, v1::INTERREFLECTION_LOCAL, "interreflection local"},
    };
    // Bounds near the errors measured on llvmpipe (at most 0.066 % RMS and 0.61 % p99 over
    // both terrains), with a margin of about 3 and 2.5.
    for (const Case& c : cases) {
      const Error e = scene.run(c);
      EXPECT_LE(e.relativeRms, 0.002) << c.name << " at " << az << ", " << el;
      EXPECT_LE(e.p99, 0.015) << c.name << " at " << az << ", " << el;
      EXPECT_EQ(e.voidMismatches, 0) << c.name << ": voids the GPU lit";
    }
  }
  // Between two states of a series (a turn of the sun in steps of 10 degrees), each interreflection
  // form: the state interpolated on the client against the server's light at that sun. The
  // sky's sectors, interpolated linearly, add a little (measured at most 0.051 % RMS and 0.196 %
  // p99 over both terrains; bounds 4 and 3 times that).
  for (const auto bounce : {v1::INTERREFLECTION_NEIGHBOURHOOD, v1::INTERREFLECTION_LOCAL,
                            v1::INTERREFLECTION_NONE}) {
    const Case c{120.0, 30.0, true, true, true, bounce, "between two states"};
    const Error e = scene.run(c, 3, 150.0, 135.0);
    EXPECT_LE(e.relativeRms, 0.002) << "between states, interreflection " << bounce;
    EXPECT_LE(e.p99, 0.006) << "between states, interreflection " << bounce;
  }
  const double tiles = static_cast<double>(scene.tiles.size()), runs = 6 * suns * tiles;
  std::printf("bytes on the wire: a tile's horizons (half floats, normals) %.0f once; its lightmap "
              "(RGB float) %.0f per lighting; a sky table of one state %zu\n",
              scene.horizonBytes / tiles, scene.lightmapBytes / runs, scene.skyBytes);
}

// The server's embedded demo terrain as terralux-server serves it (512 x 512, tiles of 256,
// 16 directions, no CRS): 4 tiles.
TEST(GpuRelight, DemoTerrainMatchesTheServersLightmaps) {
  Scene scene(service::makeDemoTerrain("demo", TerrainSpec{}, service::TerrainOptions{}));
  matchesAtThreeSunsAndEachSwitch(scene);
}

// The demo terrain with voids (three discs): the GPU leaves them black exactly where the
// server's lightmaps are NaN, and lights the rest as the server does, near them too.
TEST(GpuRelight, VoidsStayVoidsAndTheRestMatches) {
  TerrainSpec spec;
  const Heightfield f = generateTerrain(spec);
  std::vector<float> h(f.heights().begin(), f.heights().end());
  for (const auto& [cx, cy, r] : {std::tuple{100, 120, 8}, std::tuple{300, 250, 12}, std::tuple{255, 256, 4}})
    for (int y = cy - r; y <= cy + r; ++y)
      for (int x = cx - r; x <= cx + r; ++x)
        if ((x - cx) * (x - cx) + (y - cy) * (y - cy) <= r * r) h[std::size_t(y) * spec.width + x] = NAN;
  geo::Terrain t;
  t.field = Heightfield(spec.width, spec.height, spec.cell_size, spec.cell_size, std::move(h));
  Scene scene(std::make_unique<service::ServedTerrain>("voids", std::move(t), service::TerrainOptions{}));
  for (const auto bounce : {v1::INTERREFLECTION_NEIGHBOURHOOD, v1::INTERREFLECTION_LOCAL}) {
    const Error e = scene.run({135.0, 30.0, true, true, true, bounce, "with voids"});
    EXPECT_GT(e.voids, 3 * 600);
    EXPECT_EQ(e.voidMismatches, 0);
    // Near the voids the bounce's window holds them and must leave them out: measured 0.007 %
    // RMS there (0.26 % with the voids counted as black ground).
    EXPECT_LE(e.nearVoid, 0.0005);
    EXPECT_LE(e.relativeRms, 0.002);
    EXPECT_LE(e.p99, 0.015);
  }
}

// A real DEM, projected (UTM 11N: the meridian convergence turns the grid off true north,
// curvature on): all 15 level-0 tiles of 256.
TEST(GpuRelight, RealDemMatchesTheServersLightmaps) {
  const auto path = test::requireDem("bigtujunga_utm11_30m.tif");
  if (path.empty()) return;
  Scene scene(std::make_unique<service::ServedTerrain>("tuj", geo::readTerrain(path.string()),
                                                       service::TerrainOptions{}));
  v1::TerrainInfo info;
  ASSERT_TRUE(scene.client.getTerrain("tuj", info).ok());
  EXPECT_NE(info.convergence_deg(), 0.0);
#ifdef __SANITIZE_ADDRESS__
  // Under ASan the grazing sun only (the demo terrain takes all three there): the same code
  // paths, a third of the 64 s that the server's lightmaps take instrumented.
  matchesAtThreeSunsAndEachSwitch(scene, 1);
#else
  matchesAtThreeSunsAndEachSwitch(scene);
#endif
}

}  // namespace
}  // namespace terralux::render
