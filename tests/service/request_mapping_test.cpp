// The request's fields, one at a time, from the outside: a GetLightmap that sets one field to
// a non-default value returns the tile the engine computes with LightingParams built here by
// hand (degrees to radians, the proto's documented defaults), and differs from the tile of the
// same request without that field, so that a field lost on its way to the engine shows.
// A plumbing test: it compares the service with the engine it calls, so it proves the mapping
// only; the engine's values are proved against closed forms, published tables and the path
// tracer (docs/testing.md, "What the tests compare against").
#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <ImfStdIO.h>
#include <half.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <functional>

#include "client.h"
#include "geo/sun_position.h"
#include "test_server.h"

namespace terralux::service {
namespace {

// Tile (1, 1) of level 0: samples [64, 129) both ways (tiles of 64 share their edges).
constexpr int kTileX = 1, kTileY = 1;
const Window kWindow{64, 64, 65, 65};

v1::LightmapTile fetchTile(client::Client& c, const v1::LightingParameters& l) {
  v1::GetLightmapRequest req;
  req.set_terrain("demo");
  req.mutable_tile()->set_x(kTileX);
  req.mutable_tile()->set_y(kTileY);
  *req.mutable_lighting() = l;
  v1::LightmapTile tile;
  const grpc::Status st = c.getLightmap(req, tile);
  EXPECT_TRUE(st.ok()) << st.error_message();
  return tile;
}

// What the engine is expected to be asked for: its parameters, and the output quantity.
struct Expected {
  LightingParams params;
  bool radiance = false;  // albedo / pi * E instead of E
  bool ownSun = true;     // the sun's horizon swept at its azimuth over the level (default)
};

// The tile the engine computes for `e` on the whole level (its heights and geometry), cut to
// the tile's window.
std::vector<float> engineTile(const Heightfield& heights, const LightingGeometry& level,
                              const Expected& e) {
  InlineExecutor ex;
  LightingParams p = e.params;
  std::vector<float> own;
  if (e.ownSun) {
    own = makeHorizonMethod("sweep")->computeAlong(heights, HorizonOptions{}, p.sun_azimuth, ex);
    p.sun_horizon = own;
  }
  std::vector<Rgb> values = cut(relight(level, p, ex).irradiance, level.width, kWindow);
  if (e.radiance)
    for (Rgb& v : values) v = v * e.params.albedo * static_cast<float>(1 / kPi);
  return floats(values);
}

// The sun of a UTC time at a place, from the ephemeris (ERFA), into the engine's radians.
// The service takes the observer's height as the middle of the terrain's height range.
void sunAt(LightingParams& p, const char* time, double lat, double lon, double height) {
  geo::Observer where;
  where.latitude_deg = lat;
  where.longitude_deg = lon;
  where.height_m = height;
  const geo::SunPosition sun = geo::sunPosition(geo::parseIso8601(time), where);
  p.sun_azimuth = radians(sun.azimuth_deg);
  p.sun_elevation = radians(sun.elevation_deg);
}

void askTime(v1::LightingParameters& r, const char* time, double lat, double lon) {
  r.clear_sun();
  r.set_time(time);
  r.set_latitude_deg(lat);
  r.set_longitude_deg(lon);
}

using Setter = std::function<void(v1::LightingParameters&, Expected&)>;
struct Row {
  const char* field;
  Setter given;  // what the field needs to matter, on both the request and its baseline
  Setter set;    // the field itself and what it means for the engine
};

std::vector<Row> rows(double height) {
  const char* kTime = "2024-06-21T08:00:00Z";
  const Setter atTime = [=](auto& r, auto& e) {
    askTime(r, kTime, 46.5, 8.0);
    sunAt(e.params, kTime, 46.5, 8.0, height);
  };
  return {
      {"sun.azimuth_deg", {},
       [](auto& r, auto& e) {
         r.mutable_sun()->set_azimuth_deg(250);
         e.params.sun_azimuth = radians(250);
       }},
      {"sun.elevation_deg", {},
       [](auto& r, auto& e) {
         r.mutable_sun()->set_elevation_deg(12);
         e.params.sun_elevation = radians(12);
       }},
      {"time, latitude_deg, longitude_deg", {}, atTime},
      {"latitude_deg", atTime,
       [=](auto& r, auto& e) {
         r.set_latitude_deg(20);
         sunAt(e.params, kTime, 20, 8.0, height);
       }},
      {"longitude_deg", atTime,
       [=](auto& r, auto& e) {
         r.set_longitude_deg(-30);
         sunAt(e.params, kTime, 46.5, -30, height);
       }},
      {"sky = uniform", {},
       [](auto& r, auto& e) {
         r.set_sky(v1::SKY_MODEL_UNIFORM);
         e.params.sky_params.model = SkyModelKind::kUniform;
       }},
      {"sky = overcast", {},
       [](auto& r, auto& e) {
         r.set_sky(v1::SKY_MODEL_OVERCAST);
         e.params.sky_params.model = SkyModelKind::kOvercast;
       }},
      {"turbidity", {},
       [](auto& r, auto& e) {
         r.set_turbidity(7);
         e.params.sky_params.turbidity = 7;
       }},
      {"sky_radiance (uniform)",
       [](auto& r, auto& e) {
         r.set_sky(v1::SKY_MODEL_UNIFORM);
         e.params.sky_params.model = SkyModelKind::kUniform;
       },
       [](auto& r, auto& e) {
         r.set_sky_radiance(90);
         e.params.sky_params.uniform_radiance = {90, 90, 90};
       }},
      {"sky_radiance (overcast zenith)",
       [](auto& r, auto& e) {
         r.set_sky(v1::SKY_MODEL_OVERCAST);
         e.params.sky_params.model = SkyModelKind::kOvercast;
       },
       [](auto& r, auto& e) {
         r.set_sky_radiance(90);
         e.params.sky_params.overcast_zenith_radiance = 90;
       }},
      {"disable_sun", {},
       [](auto& r, auto& e) {
         r.set_disable_sun(true);
         e.params.sun = false;
       }},
      {"disable_sky", {},
       [](auto& r, auto& e) {
         r.set_disable_sky(true);
         e.params.sky = false;
       }},
      {"disable_shadows", {},
       [](auto& r, auto& e) {
         r.set_disable_shadows(true);
         e.params.shadows = false;
       }},
      {"interreflection = none", {},
       [](auto& r, auto& e) {
         r.set_interreflection(v1::INTERREFLECTION_NONE);
         e.params.interreflection = InterreflectionMode::kNone;
       }},
      {"interreflection = local", {},
       [](auto& r, auto& e) {
         r.set_interreflection(v1::INTERREFLECTION_LOCAL);
         e.params.interreflection = InterreflectionMode::kLocal;
       }},
      {"albedo (one value)", {},
       [](auto& r, auto& e) {
         r.add_albedo(0.6f);
         e.params.albedo = {0.6f, 0.6f, 0.6f};
       }},
      {"albedo (three values)", {},
       [](auto& r, auto& e) {
         for (float a : {0.1f, 0.35f, 0.7f}) r.add_albedo(a);
         e.params.albedo = {0.1f, 0.35f, 0.7f};
       }},
      {"sun_radius_deg", {},
       [](auto& r, auto& e) {
         r.set_sun_radius_deg(4);
         e.params.sun_radius = radians(4);
       }},
      // A low sun between two of the 16 directions, where the two horizons differ.
      {"sun_horizon = interpolated",
       [](auto& r, auto& e) {
         r.mutable_sun()->set_azimuth_deg(78.75);
         r.mutable_sun()->set_elevation_deg(6);
         e.params.sun_azimuth = radians(78.75);
         e.params.sun_elevation = radians(6);
       },
       [](auto& r, auto& e) {
         r.set_sun_horizon(v1::SUN_HORIZON_INTERPOLATED);
         e.ownSun = false;
       }},
      {"normal_table", {},
       [](auto& r, auto& e) {
         r.set_normal_table(true);
         e.params.normal_table = true;
       }},
      {"radiance", {},
       [](auto& r, auto& e) {
         r.set_radiance(true);
         e.radiance = true;
       }},
      {"radiance (three albedos)",
       [](auto& r, auto& e) {
         for (float a : {0.1f, 0.35f, 0.7f}) r.add_albedo(a);
         e.params.albedo = {0.1f, 0.35f, 0.7f};
       },
       [](auto& r, auto& e) {
         r.set_radiance(true);
         e.radiance = true;
       }},
      // 0.9 is above this tile's bound (a few %), so the bounce is left out of it; the engine
      // bounds it over the tile's own texels.
      {"interreflection_tolerance", {},
       [](auto& r, auto& e) {
         r.set_interreflection_tolerance(0.9);
         e.params.interreflection_tolerance = 0.9;
         e.params.interreflection_texels = {kWindow.x0, kWindow.y0, kWindow.x0 + kWindow.w,
                                            kWindow.y0 + kWindow.h};
       }},
  };
}

// Every field of LightingParameters that shapes the linear tile (horizon_tolerance_deg and
// the encodings have their own tests below): the tile equals the engine's within 1e-5
// relative (the whole level lit at once against a tile lit in its apron), and setting the
// field moves some texel by more than 0.1 %.
TEST(RequestMapping, EveryLightingFieldReachesTheEngine) {
  TestServer s;
  client::Client c(s.target());
  const LightingGeometry level = levelGeometry(s.terrain().heldLevel(0));
  const double height = 0.5 * (s.terrain().minHeight() + s.terrain().maxHeight());
  const std::vector<float> plain = client::decodeRgb(fetchTile(c, lighting()));
  for (const Row& row : rows(height)) {
    SCOPED_TRACE(row.field);
    v1::LightingParameters without = lighting();
    Expected baseline{protoDefaultLighting(135, 30)};
    if (row.given) row.given(without, baseline);
    v1::LightingParameters with = without;
    Expected expected = baseline;
    row.set(with, expected);
    const std::vector<float> got = client::decodeRgb(fetchTile(c, with));
    const std::vector<float> other =
        row.given ? client::decodeRgb(fetchTile(c, without)) : plain;
    const double error =
        worstRelative(engineTile(s.terrain().heldLevel(0), level, expected), got);
    const double effect = worstRelative(other, got);
    std::printf("  %-34s against the engine %.1e, the field's effect %.3g\n", row.field, error,
                effect);
    EXPECT_LT(error, 1e-5);
    EXPECT_GT(effect, 1e-3);
  }
}

// horizon_tolerance_deg: the tile is lit from a whole-level sweep of the direction count it
// reports (an in-memory level is planned and swept as one), not from the fixed 16.
TEST(RequestMapping, AHorizonToleranceLightsWithTheDirectionsItReports) {
  TestServer s;
  client::Client c(s.target());
  v1::LightingParameters adaptive = lighting();
  adaptive.set_horizon_tolerance_deg(0.3);
  const v1::LightmapTile tile = fetchTile(c, adaptive);
  const int directions = tile.quality().directions();
  ASSERT_TRUE(tile.quality().adaptive());
  ASSERT_NE(directions, 16) << "a tolerance that keeps the fixed count shows nothing";
  const Heightfield& f = s.terrain().heldLevel(0);
  const Expected e{protoDefaultLighting(135, 30)};
  const std::vector<float> got = client::decodeRgb(tile);
  const double error = worstRelative(engineTile(f, levelGeometry(f, directions), e), got);
  const double effect = worstRelative(client::decodeRgb(fetchTile(c, lighting())), got);
  std::printf("  %d directions: against the engine %.1e, against 16 directions %.3g\n",
              directions, error, effect);
  EXPECT_LT(error, 1e-5);
  EXPECT_GT(effect, 1e-3);
}

// 8-bit sRGB of a linear value by IEC 61966-2-1: 12.92 x up to 0.0031308, else
// 1.055 x^(1/2.4) - 0.055; x = clamp(exposure * value, 0, 1), rounded to the nearest of 255.
int srgb8(double linear, double exposure) {
  const double x = std::clamp(exposure * linear, 0.0, 1.0);
  const double v = x <= 0.0031308 ? 12.92 * x : 1.055 * std::pow(x, 1 / 2.4) - 0.055;
  return static_cast<int>(std::lround(255 * v));
}

// Bytes of a tile in ENCODING_SRGB8 that are more than one step from the formula applied to
// the float tile `linear` (one step: float against double rounding at a half).
int srgbMismatches(const v1::LightmapTile& tile, const std::vector<float>& linear,
                   double exposure, int* saturated) {
  EXPECT_EQ(tile.encoding(), v1::ENCODING_SRGB8);
  EXPECT_EQ(tile.data().size(), linear.size());
  int bad = 0;
  *saturated = 0;
  for (std::size_t i = 0; i < std::min(linear.size(), tile.data().size()); ++i) {
    const int got = static_cast<std::uint8_t>(tile.data()[i]);
    bad += std::abs(got - srgb8(linear[i], exposure)) > 1;
    *saturated += got == 255;
  }
  return bad;
}

// Largest relative difference of half-float values from the float tile: at most half a unit
// in the last place, 2^-11 (values under the smallest normal half, 6.1e-5, taken as that).
double halfError(const std::vector<float>& half, const std::vector<float>& linear) {
  if (half.size() != linear.size()) return INFINITY;
  double worst = 0;
  for (std::size_t i = 0; i < linear.size(); ++i)
    worst = std::max<double>(worst, std::fabs(half[i] - linear[i]) /
                                        std::max(std::fabs(linear[i]), 6.1e-5f));
  return worst;
}

// The R, G, B half channels of an OpenEXR file in memory, 3 floats per pixel.
std::vector<float> readExr(const std::string& bytes, int width, int height) {
  Imf::StdISStream stream;
  stream.str(bytes);
  Imf::InputFile file(stream);
  const auto box = file.header().dataWindow();
  EXPECT_EQ(box.max.x - box.min.x + 1, width);
  EXPECT_EQ(box.max.y - box.min.y + 1, height);
  std::vector<half> px(static_cast<std::size_t>(width) * height * 3);
  Imf::FrameBuffer fb;
  const char* names[3] = {"R", "G", "B"};
  for (int c = 0; c < 3; ++c)
    fb.insert(names[c], Imf::Slice(Imf::HALF, reinterpret_cast<char*>(px.data() + c),
                                   sizeof(half) * 3, sizeof(half) * 3 * width));
  file.setFrameBuffer(fb);
  file.readPixels(box.min.y, box.max.y);
  return std::vector<float>(px.begin(), px.end());
}

// The encodings as the proto documents them, each decoded here from the bytes: half floats
// (IEEE binary16, little-endian) within half a unit in the last place of the float tile, the
// default encoding half, sRGB8 by the IEC formula with the default exposure 1/1500 and a
// given one, and an OpenEXR file of the same half values.
TEST(RequestMapping, EncodingsAndExposureFollowTheProto) {
  TestServer s;
  client::Client c(s.target());
  const std::vector<float> linear = client::decodeRgb(fetchTile(c, lighting()));
  for (const v1::Encoding encoding : {v1::ENCODING_UNSPECIFIED, v1::ENCODING_RGB_HALF}) {
    v1::LightingParameters l = lighting();
    l.set_encoding(encoding);
    const v1::LightmapTile tile = fetchTile(c, l);
    EXPECT_EQ(tile.encoding(), v1::ENCODING_RGB_HALF);
    ASSERT_EQ(tile.data().size(), linear.size() * 2);
    std::vector<float> values(linear.size());
    for (std::size_t i = 0; i < linear.size(); ++i) {
      std::uint16_t bits;
      std::memcpy(&bits, tile.data().data() + 2 * i, 2);
      values[i] = fromHalf(bits);
    }
    EXPECT_LE(halfError(values, linear), std::ldexp(1.0, -11)) << "encoding " << encoding;
  }
  v1::LightingParameters l = lighting();
  l.set_encoding(v1::ENCODING_SRGB8);
  int saturated = 0;
  EXPECT_EQ(srgbMismatches(fetchTile(c, l), linear, 1.0 / 1500, &saturated), 0);
  std::printf("  sRGB8, exposure 1/1500: %d of %zu bytes at 255\n", saturated, linear.size());
  l.set_exposure(1.0 / 4000);
  EXPECT_EQ(srgbMismatches(fetchTile(c, l), linear, 1.0 / 4000, &saturated), 0);
  EXPECT_EQ(saturated, 0);  // a tile that is all white would show no exposure
  l.set_encoding(v1::ENCODING_EXR);
  const v1::LightmapTile exr = fetchTile(c, l);
  EXPECT_EQ(exr.encoding(), v1::ENCODING_EXR);
  EXPECT_LE(halfError(readExr(exr.data(), exr.width(), exr.height()), linear),
            std::ldexp(1.0, -11));
}

// StreamLightmaps' series: step i of `steps` lights its tile at azimuth
// azimuth_deg + i * (azimuth_end_deg - azimuth_deg) / steps, and says so.
TEST(RequestMapping, AnAzimuthSeriesLightsEachStepAtItsSun) {
  TestServer s;
  client::Client c(s.target());
  v1::StreamLightmapsRequest r;
  r.set_terrain("demo");
  r.set_x0(kTileX);
  r.set_x1(kTileX);
  r.set_y0(kTileY);
  r.set_y1(kTileY);
  *r.mutable_lighting() = lighting(100, 30);
  r.set_azimuth_end_deg(200);
  r.set_steps(2);
  const LightingGeometry level = levelGeometry(s.terrain().heldLevel(0));
  int tiles = 0;
  ASSERT_TRUE(c.streamLightmaps(r, [&](const v1::LightmapTile& t) {
                 ++tiles;
                 const double azimuth = 100 + 50.0 * t.step();
                 EXPECT_NEAR(t.sun_azimuth_deg(), azimuth, 1e-9);
                 const Expected e{protoDefaultLighting(azimuth, 30)};
                 EXPECT_LT(worstRelative(engineTile(s.terrain().heldLevel(0), level, e),
                                         client::decodeRgb(t)),
                           1e-5)
                     << "step " << t.step();
               }).ok());
  EXPECT_EQ(tiles, 3);
}

}  // namespace
}  // namespace terralux::service
