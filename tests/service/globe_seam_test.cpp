// A global geographic terrain served from memory closes east-west: the level geometry's
// horizons and normals at the antimeridian are those of the same columns in the middle of the
// globe turned by 180 degrees (engine/east_west_wrap.h, hooked in GeometryCache::compute).
#include <gtest/gtest.h>
#include <ogr_spatialref.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <tuple>

#include "service/geometry_cache.h"
#include "service/terrain_edits.h"

namespace terralux::service {
namespace {

constexpr int kW = 360, kH = 180;  // 1 degree cells

// Mountains straddling the antimeridian, on a globe turned `shift` columns west.
std::unique_ptr<ServedTerrain> globe(int shift) {
  geo::Terrain t;
  std::vector<float> z(static_cast<std::size_t>(kW) * kH);
  for (int r = 0; r < kH; ++r)
    for (int c = 0; c < kW; ++c) {
      const double lon = -180 + ((c + shift) % kW) + 0.5, lat = 90 - r - 0.5;
      double h = 0;
      for (const auto& [plon, plat, height] : {std::tuple{179.0, 10.0, 4000.0}, {-178.0, 12.0, 3000.0},
                                              {-179.5, 70.0, 2500.0}}) {
        const double dlon = std::remainder(lon - plon, 360.0), dlat = lat - plat;
        h += height * std::exp(-(dlon * dlon + dlat * dlat) / 9);
      }
      z[static_cast<std::size_t>(r) * kW + c] = static_cast<float>(h);
    }
  t.field = Heightfield(kW, kH, 111319, 110574, std::move(z));
  t.georef.geotransform = {-180.0 + shift, 1, 0, 90, 0, -1};
  OGRSpatialReference wgs84;
  wgs84.SetWellKnownGeogCS("WGS84");
  char* wkt = nullptr;
  wgs84.exportToWkt(&wkt);
  t.georef.wkt = wkt;
  CPLFree(wkt);
  t.georef.geographic = true;
  TerrainOptions o;
  o.tile_size = 64;
  o.directions = 8;
  return std::make_unique<ServedTerrain>("globe", std::move(t), o);
}

TEST(GlobeSeam, InMemoryLevelHorizonsAndNormalsWrapAcrossTheAntimeridian) {
  const auto seam = globe(0), turned = globe(kW / 2);
  ThreadPool pool(2);
  GeometryCache cache(256u << 20, pool);
  const auto a = cache.get(*seam, 0, 0, 0).geometry;
  GeometryCache other(256u << 20, pool);
  const auto b = other.get(*turned, 0, 0, 0).geometry;
  ASSERT_EQ(a->width, kW);
  double worstH = 0, worstN = 0;
  for (int r = 0; r < kH; ++r)
    for (int dc = -10; dc < 10; ++dc) {
      const int c = (dc + kW) % kW, t = kW / 2 + dc;
      const std::size_t i = static_cast<std::size_t>(r) * kW + c, j = static_cast<std::size_t>(r) * kW + t;
      for (int k = 0; k < a->directions; ++k)
        worstH = std::max(worstH, std::fabs(double(a->horizons.at(k, c, r)) - b->horizons.at(k, t, r)));
      const Vec3 &n = a->normals[i], &m = b->normals[j];
      worstN = std::max({worstN, std::fabs(double(n.x) - m.x), std::fabs(double(n.y) - m.y),
                         std::fabs(double(n.z) - m.z)});
      ASSERT_NEAR(a->svf[i], b->svf[j], 1e-5) << "column " << c << " row " << r;
    }
  std::printf("served globe's seam against the turned globe: horizons within %.3g rad, normals "
              "within %.3g\n", worstH, worstN);
  EXPECT_LT(worstH, 1e-5);
  EXPECT_LT(worstN, 1e-6);
}

// An edit beside the seam: the cached level is not brought up to date in place (that update
// does not wrap), so the served horizons on the far side of the seam see the new mountain,
// equal to those computed afresh from the edited globe.
TEST(GlobeSeam, AnEditBesideTheSeamIsSeenAcrossIt) {
  HeightEdit edit;
  edit.rect = {kW - 4, 20, kW - 1, 26};  // the last columns, east of 176 E
  edit.mode = EditMode::kAdd;
  edit.values = {6000};
  ThreadPool pool(2);
  const auto served = globe(0);
  GeometryCache cache(256u << 20, pool);
  cache.get(*served, 0, 0, 0);  // cached before the edit
  const EditReport report = editTerrain(*served, cache, edit, 16);
  EXPECT_EQ(report.exactLevels, 0) << "a wrapping level was updated in place";
  const auto after = cache.get(*served, 0, 0, 0).geometry;
  const auto fresh = globe(0);
  GeometryCache other(256u << 20, pool);
  editTerrain(*fresh, other, edit, 16);  // nothing cached: nothing to update
  const auto expected = other.get(*fresh, 0, 0, 0).geometry;
  double worst = 0;
  for (int r = 0; r < kH; ++r)
    for (int c = 0; c < 12; ++c)  // west of the seam's other side: 180 W to 168 W
      for (int k = 0; k < after->directions; ++k)
        worst = std::max(worst, std::fabs(double(after->horizons.at(k, c, r)) -
                                          expected->horizons.at(k, c, r)));
  EXPECT_LT(worst, 1e-6);
}

}  // namespace
}  // namespace terralux::service
