// The geographic path on the real DEMs of ../shared/data/dem (skipped when absent outside CI,
// failed in CI: dem_path.h) and on synthetic geographic rasters.
#include <GeographicLib/Geodesic.hpp>
#include <GeographicLib/UTMUPS.hpp>
#include <gdal_priv.h>
#include <gdal_utils.h>
#include <gtest/gtest.h>

#include "dem_path.h"
#include "scratch_dir.h"
#include <ogr_spatialref.h>

#include <cmath>
#include <filesystem>

#include "engine/horizon.h"
#include "engine/lighting_geometry.h"
#include "engine/lightmap.h"
#include "geo/raster_io.h"
#include "geo/raster_source.h"

namespace terralux::geo {
namespace {

namespace fs = std::filesystem;

using terralux::test::requireDem;

fs::path scratch() { return terralux::test::scratchDir("terralux-geo-test-"); }

// N46E008 (SRTM without void filling, 92.8 % valid): no NaN outside voids, voids stay nodata,
// and the texels next to voids get finite, plausible light.
TEST(RealDem, VoidsStayNodataAndNeighboursArePlausible) {
  const fs::path path = requireDem("N46E008.tif");
  if (path.empty()) return;
  const Terrain t = readTerrain(path.string());
  const Heightfield& f = t.field;
  ASSERT_TRUE(f.hasVoids());
  std::size_t voids = 0;
  for (auto v : f.voidMask()) voids += v;
  EXPECT_NEAR(1.0 - static_cast<double>(voids) / f.size(), 0.928, 0.005);  // the README's 92.8 %
  ThreadPool pool;
  HorizonOptions o;
  o.curvature = true;
  const LightingGeometry g(f, makeHorizonMethod("sweep")->compute(f, o, pool), pool);
  LightingParams p;
  p.sun_azimuth = radians(160);
  p.sun_elevation = radians(25);
  const Lightmap lm = relight(g, p, pool);
  int nextToVoid = 0;
  double meanSvfNextToVoid = 0;
  for (int r = 1; r < f.height() - 1; ++r)
    for (int c = 1; c < f.width() - 1; ++c) {
      const std::size_t i = f.index(c, r);
      if (f.voidMask()[i]) {
        ASSERT_TRUE(std::isnan(lm.irradiance[i].g));
        ASSERT_TRUE(std::isnan(g.svf[i]));
        continue;
      }
      ASSERT_TRUE(std::isfinite(lm.irradiance[i].g)) << c << "," << r;
      ASSERT_GE(g.svf[i], 0.0f);
      ASSERT_LE(g.svf[i], 1.0f);
      ASSERT_LT(lm.irradiance[i].g, 2000.0f);  // no more than sun and sky can give
      if (f.isVoid(c - 1, r) || f.isVoid(c + 1, r)) {
        ++nextToVoid;
        meanSvfNextToVoid += g.svf[i];
        // Voids lie on steep slopes; their neighbours still see part of the sky (0.1 would
        // be the floor of a 70-degree canyon).
        EXPECT_GT(g.svf[i], 0.1f);
      }
    }
  EXPECT_GT(nextToVoid, 1000);
  meanSvfNextToVoid /= nextToVoid;
  std::printf("N46E008: %d texels next to voids, mean SVF %.3f\n", nextToVoid, meanSvfNextToVoid);
  EXPECT_GT(meanSvfNextToVoid, 0.6);
  EXPECT_LT(meanSvfNextToVoid, 0.98);
}

// N49W123 + N49W124 mosaicked by a VRT: the tile that straddles the seam equals the same
// tile computed from a merged GeoTIFF.
TEST(RealDem, VrtMosaicEqualsMergedGeoTiff) {
  const fs::path east = requireDem("N49W123.tif"), west = requireDem("N49W124.tif");
  if (east.empty() || west.empty()) return;
  GDALAllRegister();
  const std::string vrt = (scratch() / "bc.vrt").string(), tif = (scratch() / "bc.tif").string();
  {
    const std::string a = west.string(), b = east.string();
    const char* inputs[] = {a.c_str(), b.c_str()};
    int err = 0;
    GDALDatasetH v = GDALBuildVRT(vrt.c_str(), 2, nullptr, inputs, nullptr, &err);
    ASSERT_TRUE(v);
    GDALDatasetH m = GDALTranslate(tif.c_str(), v, nullptr, &err);
    ASSERT_TRUE(m);
    GDALClose(m);
    GDALClose(v);
  }
  const Terrain fromVrt = readTerrain(vrt), fromTif = readTerrain(tif);
  ASSERT_EQ(fromVrt.field.width(), 2401);  // the tiles share their edge column
  ASSERT_EQ(fromVrt.field.width(), fromTif.field.width());
  EXPECT_DOUBLE_EQ(fromVrt.field.dx(), fromTif.field.dx());
  // A 300 x 300 window across the seam (column 1200), lit from each source.
  auto seamTile = [](const Terrain& t) {
    const int x0 = 1050, y0 = 400, n = 300;
    std::vector<float> h(n * n);
    for (int r = 0; r < n; ++r)
      for (int c = 0; c < n; ++c)
        h[r * n + c] = t.field.isVoid(x0 + c, y0 + r) ? NAN : t.field.at(x0 + c, y0 + r);
    const Heightfield f(n, n, t.field.dx(), t.field.dy(), h);
    InlineExecutor ex;
    HorizonOptions o;
    o.curvature = true;
    const LightingGeometry g(f, makeHorizonMethod("sweep")->compute(f, o, ex), ex);
    return relight(g, LightingParams{}, ex).irradiance;
  };
  const auto a = seamTile(fromVrt), b = seamTile(fromTif);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (std::isnan(a[i].g)) {
      EXPECT_TRUE(std::isnan(b[i].g));
      continue;
    }
    ASSERT_EQ(a[i].g, b[i].g) << i;
  }
}

// The same terrain geographic (N46E008, degrees) and reprojected to UTM 32N (GDAL warp,
// bilinear, 90 m): the sky view factor agrees where both have data. Resampling moves the
// heights; measured mean 0.0029, p99 0.022, asserted 0.01 and 0.05.
TEST(RealDem, GeographicAndProjectedCopiesAgree) {
  const fs::path whiteMountains = requireDem("N44W072.hgt");
  if (whiteMountains.empty()) return;
  GDALAllRegister();
  const std::string geo = (scratch() / "wm_geo.tif").string();
  const std::string utm = (scratch() / "wm_utm.tif").string();
  {
    // A 0.25 x 0.25 degree window around Mount Washington (fully valid SRTM).
    int err = 0;
    const std::string src = whiteMountains.string();
    GDALDatasetH in = GDALOpen(src.c_str(), GA_ReadOnly);
    const char* crop[] = {"-projwin", "-71.45", "44.40", "-71.20", "44.15", nullptr};
    GDALTranslateOptions* to = GDALTranslateOptionsNew(const_cast<char**>(crop), nullptr);
    GDALDatasetH g = GDALTranslate(geo.c_str(), in, to, &err);
    GDALTranslateOptionsFree(to);
    ASSERT_TRUE(g);
    const char* warp[] = {"-t_srs", "EPSG:32619", "-tr", "90", "90", "-r", "bilinear", nullptr};
    GDALWarpAppOptions* wo = GDALWarpAppOptionsNew(const_cast<char**>(warp), nullptr);
    GDALDatasetH u = GDALWarp(utm.c_str(), nullptr, 1, &g, wo, &err);
    GDALWarpAppOptionsFree(wo);
    ASSERT_TRUE(u);
    GDALClose(u);
    GDALClose(g);
    GDALClose(in);
  }
  auto svfOf = [](const Terrain& t) {
    ThreadPool pool;
    HorizonOptions o;
    o.curvature = true;
    return LightingGeometry(t.field, makeHorizonMethod("sweep")->compute(t.field, o, pool), pool)
        .svf;
  };
  const Terrain tg = readTerrain(geo), tu = readTerrain(utm);
  const auto sg = svfOf(tg), su = svfOf(tu);
  // Sample the UTM result at each geographic sample's position (nearest UTM sample).
  OGRSpatialReference wgs, target;
  wgs.importFromEPSG(4326);
  wgs.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  target.importFromWkt(tu.georef.wkt.c_str());
  target.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  std::unique_ptr<OGRCoordinateTransformation> ct(OGRCreateCoordinateTransformation(&wgs, &target));
  ASSERT_TRUE(ct);
  const auto& gg = tg.georef.geotransform;
  const auto& gu = tu.georef.geotransform;
  std::vector<double> diff;
  for (int r = 15; r < tg.field.height() - 15; r += 3)
    for (int c = 15; c < tg.field.width() - 15; c += 3) {
      double x = gg[0] + (c + 0.5) * gg[1], y = gg[3] + (r + 0.5) * gg[5];
      if (!ct->Transform(1, &x, &y)) continue;
      const int uc = static_cast<int>(std::floor((x - gu[0]) / gu[1]));
      const int ur = static_cast<int>(std::floor((y - gu[3]) / gu[5]));
      if (uc < 10 || ur < 10 || uc >= tu.field.width() - 10 || ur >= tu.field.height() - 10)
        continue;
      const float a = sg[tg.field.index(c, r)], b = su[tu.field.index(uc, ur)];
      if (std::isfinite(a) && std::isfinite(b)) diff.push_back(std::fabs(a - b));
    }
  ASSERT_GT(diff.size(), 1000u);
  std::sort(diff.begin(), diff.end());
  double mean = 0;
  for (double d : diff) mean += d;
  mean /= static_cast<double>(diff.size());
  const double p99 = diff[static_cast<std::size_t>(0.99 * (diff.size() - 1))];
  std::printf("geographic vs UTM SVF: mean %.4f, p99 %.4f over %zu samples\n", mean, p99,
              diff.size());
  EXPECT_LT(mean, 0.01);
  EXPECT_LT(p99, 0.05);
}

// A 1000 m wall 50 km north of the observer on a geographic (degrees) raster, read through
// GDAL: the metric cell size from the WGS 84 geodesic and the curvature drop give
// atan((1000 - d^2 / 2 R_eff) / d), R_eff = R / (1 - k), d the geodesic distance, for k = 0
// and the default 0.13. At 50 km the drop (196 m, 171 m) moves the angle by about
// d / 2 R_eff = 3.9e-3 and 3.4e-3 rad, hundreds of times the 1e-5 allowed (measured 1e-8): no
// drop, twice it, or R for R_eff fails.
TEST(GeographicPath, CurvedEarthWall) {
  GDALAllRegister();
  const std::string path = (scratch() / "wall4326.tif").string();
  const int w = 21, h = 931;
  const double cell = 0.0005;  // degrees: about 55.6 m north-south at 46 N
  const double lat0 = 46.0, lon0 = 8.0;
  {
    GDALDriver* drv = GetGDALDriverManager()->GetDriverByName("GTiff");
    std::unique_ptr<GDALDataset> ds(drv->Create(path.c_str(), w, h, 1, GDT_Float32, nullptr));
    double gt[6] = {lon0, cell, 0, lat0 + h * cell, 0, -cell};
    ds->SetGeoTransform(gt);
    OGRSpatialReference srs;
    srs.importFromEPSG(4326);
    ds->SetSpatialRef(&srs);
    std::vector<float> z(w * h);
    for (int r = 0; r < h; ++r)
      for (int c = 0; c < w; ++c) z[r * w + c] = r <= 20 ? 1000.0f : 0.0f;  // wall: rows 0..20
    ASSERT_EQ(ds->GetRasterBand(1)->RasterIO(GF_Write, 0, 0, w, h, z.data(), w, h, GDT_Float32,
                                             0, 0),
              CE_None);
  }
  const Terrain t = readTerrain(path);
  ASSERT_TRUE(t.georef.geographic);
  const int row = 920, col = 10;  // 900 rows south of the wall's edge
  // Independent distance: the geodesic between the two sample centres.
  const double latObs = lat0 + h * cell - (row + 0.5) * cell;
  const double latWall = lat0 + h * cell - (20 + 0.5) * cell;
  double d;
  GeographicLib::Geodesic::WGS84().Inverse(latObs, lon0, latWall, lon0, d);
  const double radius = 6371008.8, tolerance = 1e-5;  // R: WGS 84 mean radius (metres)
  for (const double k : {0.0, 0.13}) {
    HorizonOptions o;
    o.curvature = true;
    o.refraction = k;
    o.earth_radius = radius;
    const double got = referenceHorizon(t.field, col, row, 0.0, o);
    const double drop = d * d / (2 * radius / (1 - k));
    const double expected = std::atan((1000 - drop) / d);
    std::printf("geographic wall, k = %.2f: d = %.1f m, drop %.1f m, horizon %.8f rad, "
                "expected %.8f\n", k, d, drop, got, expected);
    ASSERT_GT(std::atan(1000 / d) - expected, 10 * tolerance);  // the drop is what is measured
    EXPECT_NEAR(got, expected, tolerance) << "k = " << k;
  }
}

// The 3-arc-second cell size of N46E008 at its central latitude (46.5 N) against
// GeographicLib's geodesic.
TEST(RealDem, GeographicCellSizeIsTheGeodesic) {
  const fs::path path = requireDem("N46E008.tif");
  if (path.empty()) return;
  const Terrain alps = readTerrain(path.string());
  double east, north;
  const auto& geod = GeographicLib::Geodesic::WGS84();
  geod.Inverse(46.5, 8.5, 46.5, 8.5 + 1.0 / 1200, east);
  geod.Inverse(46.5 - 1.0 / 2400, 8.5, 46.5 + 1.0 / 2400, 8.5, north);
  EXPECT_NEAR(alps.field.dx(), east, 0.01);
  EXPECT_NEAR(alps.field.dy(), north, 0.01);
}

// Meridian convergence of the UTM 11N DEM at its centre, from GDAL's transforms, against
// GeographicLib's transverse Mercator (its gamma, the same convention): within 1e-4 degrees.
// West of the zone's central meridian (117 W) in the north, grid north lies west of true
// north (gamma < 0, about -0.7 degrees here).
TEST(RealDem, MeridianConvergenceMatchesGeographicLib) {
  const fs::path path = requireDem("bigtujunga_utm11_30m.tif");
  if (path.empty()) return;
  const RasterSource src(path.string());
  const double got = meridianConvergenceDeg(src.georef(), src.width(), src.height());
  const auto centre = centreLatLon(src.georef(), src.width(), src.height());
  ASSERT_TRUE(centre);
  int zone;
  bool north;
  double x, y, gamma, k;
  GeographicLib::UTMUPS::Forward(centre->first, centre->second, zone, north, x, y, gamma, k, 11);
  std::printf("convergence at %.4f, %.4f: %.6f (GeographicLib %.6f) degrees\n", centre->first,
              centre->second, got, gamma);
  EXPECT_LT(gamma, -0.3);
  EXPECT_NEAR(got, gamma, 1e-4);
}

// A geographic raster's grid is north-up: no convergence.
TEST(RealDem, GeographicGridHasNoConvergence) {
  const fs::path path = requireDem("N46E008.tif");
  if (path.empty()) return;
  const RasterSource g(path.string());
  EXPECT_EQ(meridianConvergenceDeg(g.georef(), g.width(), g.height()), 0.0);
}

// Windowed reads give the same samples as the whole raster, and a geographic window takes
// the metric cell size of its own latitude (east-west cells shrink towards the pole).
TEST(RealDem, WindowedReadsMatchTheWholeRaster) {
  const fs::path path = requireDem("N46E008.tif");
  if (path.empty()) return;
  const RasterSource src(path.string());
  const Terrain whole = readTerrain(path.string());
  const Heightfield win = src.read(300, 500, 64, 40);
  for (int r = 0; r < 40; ++r)
    for (int c = 0; c < 64; ++c) {
      ASSERT_EQ(win.isVoid(c, r), whole.field.isVoid(300 + c, 500 + r));
      if (!win.isVoid(c, r)) {
        ASSERT_EQ(win.at(c, r), whole.field.at(300 + c, 500 + r));
      }
    }
  const Heightfield northern = src.read(0, 0, 10, 10, true);
  const Heightfield southern = src.read(0, src.height() - 10, 10, 10, true);
  EXPECT_LT(northern.dx(), whole.field.dx());
  EXPECT_GT(southern.dx(), whole.field.dx());
  double east;  // the geodesic length of one cell at the northern window's centre row
  const auto& g = src.georef().geotransform;
  const double lat = g[3] + g[5] * 5.0;
  GeographicLib::Geodesic::WGS84().Inverse(lat, 8.5, lat, 8.5 + g[1], east);
  EXPECT_NEAR(northern.dx(), east, 0.01);
  EXPECT_THROW(src.read(-1, 0, 10, 10), RasterError);
}

}  // namespace
}  // namespace terralux::geo

namespace terralux::geo {
namespace {

// An ESRI ASCII grid in degrees without its .prj (as colorado_front_range_srtm3.asc comes):
// read as WGS 84, its cells metres at their latitude, not 0.0008 "metres".
TEST(RasterSource, DegreesWithoutACrsAreReadAsWgs84) {
  const auto path = terralux::test::scratchDir("terralux-geo-test-") / "no_prj.asc";
  {
    std::FILE* f = std::fopen(path.c_str(), "w");
    ASSERT_NE(f, nullptr);
    std::fprintf(f, "ncols 4\nnrows 3\nxllcorner -105.8\nyllcorner 40.0\n"
                    "cellsize 0.000833333333\nNODATA_value 0\n");
    for (int r = 0; r < 3; ++r) std::fprintf(f, "1600 1610 1620 1630\n");
    std::fclose(f);
  }
  const RasterSource raster(path.string());
  EXPECT_TRUE(raster.georef().geographic);
  EXPECT_TRUE(raster.georef().hasCrs());
  // 3 arc-seconds at 40 degrees north: 92.5 m north-south, 71.0 m east-west.
  EXPECT_NEAR(raster.dy(), 92.5, 0.3);
  EXPECT_NEAR(raster.dx(), 71.0, 0.3);
}

}  // namespace
}  // namespace terralux::geo
