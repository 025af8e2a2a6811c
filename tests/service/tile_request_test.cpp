// The API's lighting translated once into the server's request model: what the zero values
// mean is said by types and by the one shared default, never re-read from the proto later.
#include <gtest/gtest.h>
#include <ogr_spatialref.h>

#include <cmath>
#include <functional>
#include <string>
#include <vector>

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

// Every field of LightingParameters at the edges the proto documents: just inside is taken,
// just outside is refused with InvalidInput naming the field (request_translation.h).
TEST(TileRequest, EachFieldIsTakenAtItsEdgesAndRefusedPastThemNamingIt) {
  using Edit = std::function<void(v1::LightingParameters&)>;
  struct Row {
    const char* what;
    Edit edit;
    const char* refusal;  // nullptr: taken
  };
  const std::vector<Row> rows = {
      {"sun and time", [](auto& l) { l.set_time("2024-06-21T12:00:00Z"); }, "not both"},
      {"neither sun nor time", [](auto& l) { l.clear_sun(); }, "lighting.sun or lighting.time"},
      {"albedo of 2 values", [](auto& l) { l.clear_albedo(); l.add_albedo(0.2f); l.add_albedo(0.3f); },
       "1 or 3 values"},
      {"albedo of 4 values",
       [](auto& l) { l.clear_albedo(); for (int i = 0; i < 4; ++i) l.add_albedo(0.2f); }, "1 or 3 values"},
      {"albedo 0", [](auto& l) { l.clear_albedo(); l.add_albedo(0); }, nullptr},
      {"albedo 0.999", [](auto& l) { l.clear_albedo(); l.add_albedo(0.999f); }, nullptr},
      {"albedo 1", [](auto& l) { l.clear_albedo(); l.add_albedo(1); }, "albedo"},
      {"albedo -0.01 in green",
       [](auto& l) { l.clear_albedo(); l.add_albedo(0.2f); l.add_albedo(-0.01f); l.add_albedo(0.2f); },
       "albedo"},
      {"turbidity 1.7", [](auto& l) { l.set_turbidity(1.7); }, nullptr},
      {"turbidity 10", [](auto& l) { l.set_turbidity(10); }, nullptr},
      {"turbidity 1.6", [](auto& l) { l.set_turbidity(1.6); }, "turbidity"},
      {"turbidity 10.1", [](auto& l) { l.set_turbidity(10.1); }, "turbidity"},
      {"sky radiance -1", [](auto& l) { l.set_sky_radiance(-1); }, "sky_radiance"},
      {"sun radius 44.9", [](auto& l) { l.set_sun_radius_deg(44.9); }, nullptr},
      {"sun radius 45", [](auto& l) { l.set_sun_radius_deg(45); }, "sun disc radius"},
      {"sun radius -1", [](auto& l) { l.set_sun_radius_deg(-1); }, "sun disc radius"},
      {"elevation 90", [](auto& l) { l.mutable_sun()->set_elevation_deg(90); }, nullptr},
      {"elevation -90", [](auto& l) { l.mutable_sun()->set_elevation_deg(-90); }, nullptr},
      {"elevation 90.1", [](auto& l) { l.mutable_sun()->set_elevation_deg(90.1); }, "elevation"},
      {"azimuth NaN", [](auto& l) { l.mutable_sun()->set_azimuth_deg(NAN); }, "azimuth"},
      {"horizon tolerance 45", [](auto& l) { l.set_horizon_tolerance_deg(45); }, nullptr},
      {"horizon tolerance 45.1", [](auto& l) { l.set_horizon_tolerance_deg(45.1); }, "horizon_tolerance_deg"},
      {"horizon tolerance -0.1", [](auto& l) { l.set_horizon_tolerance_deg(-0.1); }, "horizon_tolerance_deg"},
      {"interreflection tolerance 0.99", [](auto& l) { l.set_interreflection_tolerance(0.99); }, nullptr},
      {"interreflection tolerance 1", [](auto& l) { l.set_interreflection_tolerance(1); },
       "interreflection_tolerance"},
      {"sky model 99", [](auto& l) { l.set_sky(static_cast<v1::SkyModel>(99)); }, "lighting.sky"},
      {"interreflection 99", [](auto& l) { l.set_interreflection(static_cast<v1::Interreflection>(99)); },
       "lighting.interreflection"},
      {"encoding 99", [](auto& l) { l.set_encoding(static_cast<v1::Encoding>(99)); }, "lighting.encoding"},
      {"sun horizon 99", [](auto& l) { l.set_sun_horizon(static_cast<v1::SunHorizon>(99)); },
       "lighting.sun_horizon"},
      {"exposure infinite", [](auto& l) { l.set_exposure(INFINITY); }, "exposure"},
  };
  for (const Row& row : rows) {
    v1::LightingParameters l = lighting();
    row.edit(l);
    std::string error;
    try {
      tileRequestFrom(l);
    } catch (const InvalidInput& e) {
      error = e.what();
    }
    if (!row.refusal)
      EXPECT_EQ(error, "") << row.what;
    else
      EXPECT_NE(error.find(row.refusal), std::string::npos) << row.what << ": '" << error << "'";
  }
}

}  // namespace
}  // namespace terralux::service
