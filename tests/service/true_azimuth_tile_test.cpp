// GetHorizonTile on a projected terrain names true azimuths: plane k holds the horizon at
// true azimuth k * 360 / D. Near a UTM zone edge (zone 11 at 120.1 W, 64 N, convergence -2.8
// degrees) the planes are scored against the exact reference marched at each texel's grid
// azimuth, true azimuth minus the texel's own convergence from GeographicLib.
#include <GeographicLib/UTMUPS.hpp>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "client.h"
#include "service/tile_encoding.h"
#include "test_server.h"
#include "zone_edge_terrain.h"

namespace terralux::service {
namespace {

std::unique_ptr<ServedTerrain> utmTerrain() {
  TerrainOptions options;
  options.tile_size = 64;
  return std::make_unique<ServedTerrain>("demo", test::zoneEdgeTerrain(), options);
}

TEST(TrueAzimuthTile, HorizonTileDirectionsAreTrueAzimuths) {
  TestServer s(2, {}, nullptr, utmTerrain());
  client::Client c(s.target());
  const Heightfield& f = s.terrain().heldLevel(0);
  const auto gt = s.terrain().georef().geotransform;
  EXPECT_LT(s.terrain().convergenceDeg(), -2.5);
  v1::GetHorizonTileRequest h;
  h.set_terrain("demo");
  h.mutable_tile()->set_x(1);
  h.mutable_tile()->set_y(1);
  h.set_half_float(true);
  v1::HorizonTile ht;
  ASSERT_TRUE(c.getHorizonTile(h, ht).ok());
  const int size = ht.width(), d = ht.directions(), x0 = 64, y0 = 64;
  const std::size_t n = static_cast<std::size_t>(size) * size;
  HorizonOptions exact;
  exact.curvature = true;
  // (The reference is exact between its samples: no finer steps needed.)
  std::vector<double> atTrue, atGrid;
  for (int row = 0; row < size; row += 4)
    for (int col = 0; col < size; col += 4) {
      double lat, lon, gamma, k;
      GeographicLib::UTMUPS::Reverse(11, true, gt[0] + gt[1] * (x0 + col + 0.5),
                                     gt[3] + gt[5] * (y0 + row + 0.5), lat, lon, gamma, k);
      for (int dir = 0; dir < d; ++dir) {
        std::uint16_t bits;
        std::memcpy(&bits, ht.angles().data() + 2 * (dir * n + row * size + col), 2);
        const double got = degrees(fromHalf(bits)), az = radians(dir * 360.0 / d);
        atTrue.push_back(std::fabs(
            got - degrees(referenceHorizon(f, x0 + col, y0 + row, az - radians(gamma), exact))));
        atGrid.push_back(
            std::fabs(got - degrees(referenceHorizon(f, x0 + col, y0 + row, az, exact))));
      }
    }
  auto median = [](std::vector<double> v) {
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return v[v.size() / 2];
  };
  std::printf("tile (1, 1), %d directions: median error at true azimuths %.4f, read as grid "
              "azimuths %.4f degrees\n", d, median(atTrue), median(atGrid));
  EXPECT_LE(median(atTrue), 0.04);  // measured 0.029: the sweep off the axes, half floats
  EXPECT_GT(median(atGrid), 0.1);  // the control: what grid-azimuth planes hold
}

}  // namespace
}  // namespace terralux::service
