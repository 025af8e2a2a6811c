// Stability where methods fail: terrains and lights chosen to break them. For each scene and
// every horizon method: all outputs finite and in range, small input changes give small
// output changes, and each method's error against `reference` is printed (and recorded as a
// test property) for docs/stability.md.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <map>
#include <tuple>

#include <GeographicLib/Geodesic.hpp>
#include <gdal_priv.h>
#include <ogr_spatialref.h>
#include <unistd.h>

#include "engine/far_field.h"
#include "engine/horizon.h"
#include "engine/lighting_geometry.h"
#include "engine/lightmap.h"
#include "engine/terrain_generator.h"
#include "geo/raster_io.h"
#include "geo/sun_position.h"

namespace terralux::test {
namespace {

const std::vector<std::string> kMethods = {"reference", "sweep", "scan", "seed"};

template <class F>
Heightfield scene(int n, double cell, F&& height) {
  Heightfield f(n, n, cell, cell);
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c) f.set(c, r, static_cast<float>(height(c, r)));
  return f;
}

struct Check {
  double horizonMeanDeg = 0, horizonMaxDeg = 0;  // against reference
  // Against the reference searching as far as the method does (scan and seed: their short
  // directions to kScanCells); the same as horizonMeanDeg for the full-distance methods.
  double inRangeMeanDeg = 0;
};

// How far scan, and the short directions of seed, search: HorizonOptions::scan_cells cells,
// written out here so that a change to the methods' reach shows as an error.
constexpr double kScanCells = 32;

// Mean and largest |a - b| in degrees over the non-void texels of every direction.
std::pair<double, double> horizonError(const Heightfield& f, const HorizonField& a,
                                       const HorizonField& b) {
  double mean = 0, worst = 0;
  std::size_t n = 0;
  for (int k = 0; k < a.directions(); ++k)
    for (std::size_t i = 0; i < f.size(); ++i) {
      if (f.voidMask()[i]) continue;
      const double e = degrees(std::fabs(a.plane(k)[i] - b.plane(k)[i]));
      mean += e;
      worst = std::max(worst, e);
      ++n;
    }
  return {mean / static_cast<double>(n), worst};
}

// Every output of `method` on `f` finite and in range; returns its error against reference.
Check checkMethod(const std::string& name, const Heightfield& f, const std::string& method,
                  const HorizonField* reference, HorizonField* out = nullptr) {
  ThreadPool pool(2);
  HorizonOptions o;
  o.directions = method == "seed" ? 8 : 16;
  // Counts failures and reports the first, so a broken method does not flood the log.
  std::size_t bad = 0;
  std::string first;
  auto ok = [&](bool condition, const char* what) {
    if (!condition && bad++ == 0) first = what;
  };
  HorizonField h = makeHorizonMethod(method)->compute(f, o, pool);
  for (int k = 0; k < h.directions(); ++k)
    for (std::size_t i = 0; i < f.size(); ++i) {
      const float a = h.plane(k)[i];
      if (f.voidMask()[i]) {
        ok(std::isnan(a), "a void's horizon must stay NaN");
      } else {
        ok(std::isfinite(a) && a >= -kHalfPi - 1e-6 && a <= kHalfPi + 1e-6,
           "horizon finite, in [-pi/2, pi/2]");
      }
    }
  Check c;
  if (reference && h.directions() == reference->directions())
    std::tie(c.horizonMeanDeg, c.horizonMaxDeg) = horizonError(f, h, *reference);
  c.inRangeMeanDeg = c.horizonMeanDeg;
  const LightingGeometry g(f, h, pool);
  for (std::size_t i = 0; i < f.size(); ++i) {
    if (f.voidMask()[i]) continue;
    ok(g.svf[i] >= 0.f && g.svf[i] <= 1.f, "SVF in [0, 1]");
  }
  for (double el : {-1.0, 0.0, 0.5, 20.0}) {
    LightingParams p;
    p.sun_azimuth = radians(112.5);
    p.sun_elevation = radians(el);
    const Lightmap lm = relight(g, p, pool);
    // Below the astronomical horizon the sun adds nothing (a texel whose own horizon lies
    // lower, on a peak or at the raster's edge, may see part of the disc: no light either).
    p.sky = false;
    const Lightmap sunOnly = relight(g, p, pool);
    if (el < -0.3)
      for (std::size_t i = 0; i < f.size(); ++i)
        if (!f.voidMask()[i]) ok(sunOnly.irradiance[i].g == 0.f, "no sunlight below the horizon");
    const auto vis = sunVisibility(g, p.sun_azimuth, p.sun_elevation, p.sun_radius, pool);
    for (std::size_t i = 0; i < f.size(); ++i) {
      if (f.voidMask()[i]) continue;
      ok(std::isfinite(lm.irradiance[i].r) && lm.irradiance[i].r >= 0, "irradiance finite, >= 0");
      ok(vis[i] >= 0.f && vis[i] <= 1.f, "sun visibility in [0, 1]");

    }
  }
  EXPECT_EQ(bad, 0u) << name << ", " << method << ": " << bad << " bad values, first: " << first;
  std::printf("%-22s %-9s horizon error vs reference: mean %.3f max %.2f deg\n", name.c_str(),
              method.c_str(), c.horizonMeanDeg, c.horizonMaxDeg);
  if (out) *out = std::move(h);
  return c;
}

// The reference over D directions, searching to maxDistance metres.
HorizonField referenceTo(const Heightfield& f, int directions, double maxDistance) {
  ThreadPool pool(2);
  HorizonOptions o;
  o.directions = directions;
  o.max_distance = maxDistance;
  return makeHorizonMethod("reference")->compute(f, o, pool);
}

// All methods on a scene; returns each one's error.
std::map<std::string, Check> checkAll(const std::string& name, const Heightfield& f) {
  std::map<std::string, Check> out;
  HorizonField ref;
  out["reference"] = checkMethod(name, f, "reference", nullptr, &ref);
  const double inf = std::numeric_limits<double>::infinity();
  const double scanReach = kScanCells * std::max(f.dx(), f.dy());
  const HorizonField ref8 = referenceTo(f, 8, inf);  // for seed's 8 directions
  // What scan and seed should find: the reference to their reach, seed's two directions along
  // the sun's path (azimuths 90 and 270 of its 8) to the full distance.
  const HorizonField scanRef = referenceTo(f, 16, scanReach);
  HorizonField seedRef = referenceTo(f, 8, scanReach);
  for (int k : {2, 6}) std::copy_n(ref8.plane(k).data(), f.size(), seedRef.plane(k).data());
  for (std::size_t m = 1; m < kMethods.size(); ++m) {
    const std::string& method = kMethods[m];
    HorizonField h;
    out[method] = checkMethod(name, f, method, method == "seed" ? &ref8 : &ref, &h);
    if (method == "sweep") continue;
    out[method].inRangeMeanDeg =
        horizonError(f, h, method == "seed" ? seedRef : scanRef).first;
    std::printf("%-22s %-9s within its reach vs reference: mean %.4f deg\n", name.c_str(),
                method.c_str(), out[method].inRangeMeanDeg);
  }
  for (const auto& [m, c] : out) {
    ::testing::Test::RecordProperty(name + "." + m + ".mean_deg", std::to_string(c.horizonMeanDeg));
  }
  return out;
}

// Mean errors (degrees) of scan and seed against the reference searching as far as they do:
// bounds about twice what they measure on each scene (printed "within its reach"), so that
// a method that searches less far than it says, or samples its range worse, fails.
void expectWithinReach(const std::map<std::string, Check>& e, double scan, double seed) {
  EXPECT_LT(e.at("scan").inRangeMeanDeg, scan);
  EXPECT_LT(e.at("seed").inRangeMeanDeg, seed);
}

TEST(Stability, SingleTexelSpike) {
  const auto e = checkAll("spike", scene(97, 30, [](int c, int r) { return c == 48 && r == 48 ? 500 : 0; }));
  EXPECT_LT(e.at("sweep").horizonMeanDeg, 0.2);
  expectWithinReach(e, 0.06, 0.09);  // measured 0.031, 0.047
}

TEST(Stability, KnifeEdgeRidgesOffAxis) {
  for (double az : {22.5, 33.7}) {
    const double s = std::sin(radians(az)), co = std::cos(radians(az));
    // A ridge one texel wide through the centre, running along azimuth az.
    const Heightfield f = scene(97, 30, [&](int c, int r) {
      const double x = c - 48, y = -(r - 48);
      return std::fabs(x * co - y * s) < 0.5 ? 400.0 : 0.0;
    });
    const auto e = checkAll("ridge " + std::to_string(az).substr(0, 4), f);
    // The worst case of the sweep (docs/stability.md): a ridge one texel wide, across the
    // sweep's lines, next to the texels it shades. Bounded, not small.
    EXPECT_LT(e.at("sweep").horizonMeanDeg, 1.5);
    expectWithinReach(e, 1.0, 1.6);  // measured 0.37, 0.54 (22.5); 0.66, 1.04 (33.7)
  }
}

TEST(Stability, VerticalCliffAndThousandMetreSteps) {
  const auto cliff = checkAll("cliff", scene(97, 30, [](int c, int) { return c < 48 ? 0 : 1000; }));
  EXPECT_LT(cliff.at("sweep").horizonMeanDeg, 0.15);  // measured 0.067
  expectWithinReach(cliff, 0.15, 0.12);                // measured 0.074, 0.062
  const auto e = checkAll("steps", scene(97, 30, [](int c, int) { return 1000.0 * (c / 12); }));
  // Each step is a cliff within half a cell of the texels at its foot, where the sweep's
  // lines and the reference's ray see different sub-cell slopes (docs/stability.md).
  EXPECT_LT(e.at("sweep").horizonMeanDeg, 0.4);
  expectWithinReach(e, 0.18, 0.01);  // measured 0.088, 0.0001
}

TEST(Stability, VoidsNextToPeaks) {
  Heightfield f = scene(97, 30, [](int c, int r) {
    return 1500 * std::exp(-((c - 40) * (c - 40) + (r - 48) * (r - 48)) / 60.0);
  });
  for (int r = 40; r < 56; ++r)
    for (int c = 44; c < 60; ++c) f.setVoid(c, r);
  f.fillVoids();
  const auto e = checkAll("voids by a peak", f);
  EXPECT_LT(e.at("sweep").horizonMeanDeg, 0.03);  // measured 0.010
  expectWithinReach(e, 0.1, 0.1);                 // measured 0.047, 0.047
}

TEST(Stability, PerfectlyFlatTile) {
  const Heightfield f = scene(65, 30, [](int, int) { return 250; });
  for (const std::string& m : kMethods) {
    ThreadPool pool(2);
    HorizonOptions o;
    const HorizonField h = makeHorizonMethod(m)->compute(f, o, pool);
    const LightingGeometry g(f, h, pool);
    for (std::size_t i = 0; i < f.size(); ++i) ASSERT_NEAR(g.svf[i], 1.0f, 1e-5f) << m;
    for (int k = 0; k < h.directions(); ++k)
      for (float a : h.plane(k)) ASSERT_LE(a, 1e-6f) << m;  // nothing rises
  }
}

// Float precision: 8000 m of base height on 1 m cells must not change the horizons of a
// small relief (the same relief at 0 m gives the same angles within 0.05 degrees).
TEST(Stability, EightThousandMetresOnOneMetreCells) {
  auto relief = [](int c, int r) { return 2.0 * std::sin(c * 0.21) * std::cos(r * 0.17); };
  const Heightfield low = scene(97, 1, relief);
  const Heightfield high = scene(97, 1, [&](int c, int r) { return 8000 + relief(c, r); });
  for (const std::string& m : kMethods) {
    ThreadPool pool(2);
    HorizonOptions o;
    o.directions = m == "seed" ? 8 : 16;
    const HorizonField a = makeHorizonMethod(m)->compute(low, o, pool);
    const HorizonField b = makeHorizonMethod(m)->compute(high, o, pool);
    double worst = 0;
    for (int k = 0; k < a.directions(); ++k)
      for (std::size_t i = 0; i < low.size(); ++i)
        worst = std::max(worst, degrees(std::fabs(a.plane(k)[i] - b.plane(k)[i])));
    std::printf("8000 m on 1 m cells    %-9s worst change %.4f deg\n", m.c_str(), worst);
    EXPECT_LT(worst, 0.05) << m;
  }
}

// Continuity in the sun's elevation: from -2 to 10 degrees in 0.05-degree steps over a
// ridge, the mean sun visibility and irradiance never jump by more than the sun's disc
// allows (a 0.05-degree step moves at most a tenth of the disc's 0.53 degrees). Per texel as
// well, where a point sun would jump from 0 to 1: the disc's V(x) = 1/2 + (x sqrt(1 - x^2) +
// asin x) / pi, x = (e - h) / r, has slope dV/de = 2 sqrt(1 - x^2) / (pi r) <= 2 / (pi r), so
// a step of de moves V by at most 2 de / (pi r) = 0.1194, in sunVisibility and in relight()
// (its shadowed over its unshadowed irradiance). Allow 0.12.
TEST(Stability, SunGrazingARidgeIsContinuousInElevation) {
  TerrainSpec spec;
  spec.width = spec.height = 129;
  spec.seed = 9;
  const Heightfield f = generateTerrain(spec);
  ThreadPool pool(2);
  HorizonOptions o;
  const LightingGeometry g(f, makeHorizonMethod("sweep")->compute(f, o, pool), pool);
  double prevVis = -1, prevE = -1, worstVis = 0, worstE = 0;
  const double stepDeg = 0.05;
  std::vector<double> prevTexelVis(f.size(), NAN), prevTexelRelit(f.size(), NAN);
  double worstTexelVis = 0, worstTexelRelit = 0;
  for (double el = -2; el <= 10; el += stepDeg) {
    LightingParams p;
    p.sun_azimuth = radians(101);
    p.sun_elevation = radians(el);
    p.sky = false;
    p.interreflection = InterreflectionMode::kNone;
    const auto vis = sunVisibility(g, p.sun_azimuth, p.sun_elevation, p.sun_radius, pool);
    const Lightmap lm = relight(g, p, pool);
    double v = 0, e = 0;
    for (std::size_t i = 0; i < f.size(); ++i) v += vis[i], e += lm.irradiance[i].g;
    p.shadows = false;
    const Lightmap open = relight(g, p, pool);
    for (std::size_t i = 0; i < f.size(); ++i) {
      // NaN where the sun does not reach the texel at all (it faces away, or below -1 degree):
      // fmax then keeps the worst so far.
      const double relit = open.irradiance[i].g > 0 ? lm.irradiance[i].g / open.irradiance[i].g : NAN;
      worstTexelVis = std::fmax(worstTexelVis, std::fabs(vis[i] - prevTexelVis[i]));
      worstTexelRelit = std::fmax(worstTexelRelit, std::fabs(relit - prevTexelRelit[i]));
      prevTexelVis[i] = vis[i];
      prevTexelRelit[i] = relit;
    }
    v /= static_cast<double>(f.size());
    e /= static_cast<double>(f.size());
    if (prevVis >= 0) {
      worstVis = std::max(worstVis, std::fabs(v - prevVis));
      worstE = std::max(worstE, std::fabs(e - prevE));
    }
    prevVis = v;
    prevE = e;
  }
  std::printf("sun -2..10 deg in 0.05 steps: largest step in mean visibility %.4f, irradiance %.2f W/m^2\n",
              worstVis, worstE);
  EXPECT_LT(worstVis, 0.03);
  EXPECT_LT(worstE, 15.0);
  std::printf("largest step of one texel: visibility %.4f, relit fraction %.4f (disc: %.4f)\n",
              worstTexelVis, worstTexelRelit, 2 * radians(stepDeg) / (kPi * kSunAngularRadius));
  EXPECT_LT(worstTexelVis, 0.12);
  EXPECT_LT(worstTexelRelit, 0.12);
}

// A tall mountain just outside a windowed tile's apron: only the far field can see it, and
// it does: mean within 0.3 and worst within 1 degree of the whole-terrain sweep (its far
// horizon turns fast across the tile; the interpolation between evaluation points is what
// errs).
TEST(Stability, MountainJustOutsideTheApron) {
  const int n = 256;
  const Heightfield f = scene(n, 30, [](int c, int r) {
    return 2500 * std::exp(-((c - 150) * (c - 150) + (r - 64) * (r - 64)) / 200.0);
  });
  ThreadPool pool(2);
  HorizonOptions o;
  const auto sweep = makeHorizonMethod("sweep");
  const HorizonField whole = sweep->compute(f, o, pool);
  // Tile: columns 0..63, rows 32..95; apron 32: the window ends at column 95, the mountain's
  // flank starts beyond it.
  const Heightfield near = f.crop(0, 0, 96, 128);
  const HeightPyramid pyramid(f);
  FarFieldOptions far;
  far.near_distance = 32 * 30;
  const HorizonField h = nearAndFarHorizons(*sweep, near, 0, 32, 64, 64, 0, 0, 1, pyramid.levels, far, o, pool);
  const HorizonField windowOnly = sweep->compute(near, o, pool);
  double worst = 0, missed = 0, mean = 0;
  for (int r = 0; r < 64; ++r)
    for (int c = 0; c < 64; ++c) {
      mean += degrees(std::fabs(h.at(4, c, r) - whole.at(4, c, 32 + r))) / 4096;
      worst = std::max(worst, degrees(std::fabs(h.at(4, c, r) - whole.at(4, c, 32 + r))));
      missed = std::max(missed, degrees(std::fabs(windowOnly.at(4, c, 32 + r) - whole.at(4, c, 32 + r))));
    }
  std::printf("mountain beyond the apron, east: far field mean %.3f worst %.3f deg, window alone worst %.2f deg\n",
              mean, worst, missed);
  EXPECT_GT(missed, 5.0);  // the window alone misses it
  EXPECT_LT(mean, 0.3);
  EXPECT_LT(worst, 1.0);
}

// Geographic tiles at 89.9 degrees north and across the antimeridian: finite, in range.
TEST(Stability, GeographicNearThePoleAndAcrossTheAntimeridian) {
  GDALAllRegister();
  const auto dir = std::filesystem::temp_directory_path();
  for (const auto& [name, lon0, lat0] :
       {std::tuple{"pole", 10.0, 89.95}, std::tuple{"antimeridian", 179.9, 60.1}}) {
    const std::string path = (dir / ("terralux-stab-" + std::string(name) + std::to_string(getpid()) + ".tif")).string();
    std::vector<float> z(64 * 64);
    for (int r = 0; r < 64; ++r)
      for (int c = 0; c < 64; ++c) z[r * 64 + c] = static_cast<float>(300 * std::sin(c * 0.2) * std::sin(r * 0.15) + 400);
    geo::Georeference g;
    const double cellLon = 0.003125, cellLat = 0.0015625;  // degrees
    g.geotransform = {lon0, cellLon, 0, lat0, 0, -cellLat};  // ends at 89.85 / 60.0
    OGRSpatialReference srs;
    srs.importFromEPSG(4326);
    char* wkt = nullptr;
    srs.exportToWkt(&wkt);
    g.wkt = wkt;
    CPLFree(wkt);
    g.geographic = true;
    geo::writeGeoTiff(path, 64, 64, {z}, {"height"}, g);
    const geo::Terrain t = geo::readTerrain(path);
    std::filesystem::remove(path);
    EXPECT_GT(t.field.dx(), 0.1);  // metric even near the pole
    // The WGS 84 geodesic lengths of one cell east-west and north-south at the raster's
    // middle latitude (89.9 N: 0.61 m east-west; 60.05 N: 174 m), within 1 %.
    const double midLat = lat0 - 32 * cellLat, lon = lon0 + 32 * cellLon;
    double dxTrue, dyTrue;
    const auto& wgs84 = GeographicLib::Geodesic::WGS84();
    wgs84.Inverse(midLat, lon, midLat, lon + cellLon, dxTrue);
    wgs84.Inverse(midLat - cellLat / 2, lon, midLat + cellLat / 2, lon, dyTrue);
    EXPECT_NEAR(t.field.dx(), dxTrue, 0.01 * dxTrue) << name;
    EXPECT_NEAR(t.field.dy(), dyTrue, 0.01 * dyTrue) << name;
    std::printf("%-12s cell %.2f x %.2f m (geodesic %.2f x %.2f m)\n", name, t.field.dx(),
                t.field.dy(), dxTrue, dyTrue);
    checkMethod(std::string("geographic ") + name, t.field, "sweep", nullptr);
    const auto centre = geo::centreLatLon(t.georef, 64, 64);
    ASSERT_TRUE(centre);
    geo::Observer at;
    at.latitude_deg = centre->first;
    at.longitude_deg = centre->second;
    const geo::SunPosition p = geo::sunPosition(geo::parseIso8601("2024-06-21T12:00:00Z"), at);
    EXPECT_TRUE(std::isfinite(p.azimuth_deg) && std::isfinite(p.elevation_deg));
  }
  // The same place as longitude 180.05 and -179.95: the same sun.
  geo::Observer east, west;
  east.latitude_deg = west.latitude_deg = 60.05;
  east.longitude_deg = 180.05;
  west.longitude_deg = -179.95;
  const auto t = geo::parseIso8601("2024-03-01T03:00:00Z");
  EXPECT_NEAR(geo::sunPosition(t, east).azimuth_deg, geo::sunPosition(t, west).azimuth_deg, 1e-9);
}

}  // namespace
}  // namespace terralux::test
