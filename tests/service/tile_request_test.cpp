// The API's lighting translated once into the server's request model: what the zero values
// mean is said by types and by the one shared default, never re-read from the proto later.
#include <gtest/gtest.h>
#include <ogr_spatialref.h>

#include "service/request_translation.h"
#include "terralux/v1/defaults.h"
#include "test_server.h"

namespace terralux::service {
namespace {

TEST(TileRequest, ZeroValuesBecomeTheDocumentedDefaults) {
  const TileRequest plain = tileRequestFrom(lighting());  // sets the sun and float RGB only
  EXPECT_EQ(plain.exposure, v1::kDefaultExposure);
  EXPECT_EQ(plain.exposure, 1.0 / 1500);  // what the proto documents for exposure 0
  EXPECT_FALSE(plain.horizon_tolerance_deg.has_value());
  EXPECT_EQ(plain.encoding, TileEncoding::kRgbFloat);
  EXPECT_EQ(plain.quantity, TileQuantity::kIrradiance);

  v1::LightingParameters l = lighting();
  l.clear_encoding();
  EXPECT_EQ(tileRequestFrom(l).encoding, TileEncoding::kRgbHalf);
  l.set_encoding(v1::ENCODING_SRGB8);
  l.set_exposure(0.01);
  l.set_horizon_tolerance_deg(2);
  l.set_radiance(true);
  const TileRequest set = tileRequestFrom(l);
  EXPECT_EQ(set.encoding, TileEncoding::kSrgb8);
  EXPECT_EQ(set.exposure, 0.01);
  ASSERT_TRUE(set.horizon_tolerance_deg.has_value());
  EXPECT_EQ(*set.horizon_tolerance_deg, 2);
  EXPECT_EQ(set.quantity, TileQuantity::kRadiance);
  l.set_encoding(v1::ENCODING_EXR);
  EXPECT_EQ(tileRequestFrom(l).encoding, TileEncoding::kExr);
  l.set_exposure(-1);
  EXPECT_THROW(tileRequestFrom(l), InvalidInput);
}

// A job's sun: grid radians for the horizons (the convergence taken off once), the true
// degrees for the reply.
TEST(TileRequest, AJobCarriesTheSunInGridRadiansAndTheReplysDegrees) {
  // A projected terrain west of its UTM zone's central meridian, where grid north is off
  // true north.
  OGRSpatialReference srs;
  ASSERT_EQ(srs.importFromEPSG(32611), OGRERR_NONE);
  char* wkt = nullptr;
  srs.exportToWkt(&wkt);
  TerrainSpec spec;
  spec.width = spec.height = 65;
  geo::Terrain t;
  t.field = generateTerrain(spec);
  t.georef.wkt = wkt;
  CPLFree(wkt);
  t.georef.geotransform = {400000, 30, 0, 3800000, 0, -30};
  const auto terrain = std::make_unique<ServedTerrain>("utm", std::move(t), TerrainOptions{});
  ASSERT_LT(terrain->convergenceDeg(), -0.3);
  const TileJob j = jobFor(*terrain, {1, 2, 3}, 4, 135, 30, "t");
  EXPECT_EQ(j.tile, (TileRef{1, 2, 3}));
  EXPECT_EQ(j.step, 4);
  EXPECT_DOUBLE_EQ(j.grid_azimuth, radians(135 - terrain->convergenceDeg()));
  EXPECT_DOUBLE_EQ(j.elevation, radians(30));
  EXPECT_EQ(j.azimuth_deg, 135);
  EXPECT_DOUBLE_EQ(j.elevation_deg, 30);
  EXPECT_EQ(j.time, "t");
}

}  // namespace
}  // namespace terralux::service
