// terralux-bake run as a user would, its files read back with GDAL and OpenEXR; and the runs
// that must fail, with their messages.
#include <GeographicLib/Geodesic.hpp>
#include <GeographicLib/UTMUPS.hpp>
#include <ImfInputFile.h>
#include <ImfRgbaFile.h>
#include <gdal_priv.h>
#include <gtest/gtest.h>

#include "dem_path.h"
#include "globe_terrain.h"
#include "tools/bake_run.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <iterator>
#include <sstream>

namespace {

namespace fs = std::filesystem;
using namespace terralux::test;

// A Float32 GeoTIFF DEM of w x h samples, heights from height(col, row); epsg 0 leaves it
// without a CRS (a local grid in metres).
template <typename HeightOf>
void writeDem(const fs::path& path, int w, int h, const double (&gt)[6], int epsg,
              HeightOf height) {
  GDALAllRegister();
  GDALDriver* drv = GetGDALDriverManager()->GetDriverByName("GTiff");
  std::unique_ptr<GDALDataset, Closer> ds(drv->Create(path.c_str(), w, h, 1, GDT_Float32, nullptr));
  ASSERT_TRUE(ds);
  double g[6];
  std::copy(gt, gt + 6, g);
  ds->SetGeoTransform(g);
  if (epsg) {
    OGRSpatialReference srs;
    srs.importFromEPSG(epsg);
    ds->SetSpatialRef(&srs);
  }
  std::vector<float> v(static_cast<std::size_t>(w) * h);
  for (int r = 0; r < h; ++r)
    for (int c = 0; c < w; ++c) v[static_cast<std::size_t>(r) * w + c] = height(c, r);
  ASSERT_EQ(ds->GetRasterBand(1)->RasterIO(GF_Write, 0, 0, w, h, v.data(), w, h, GDT_Float32, 0, 0),
            CE_None);
}

TEST(Bake, SvfOfTheDemoTerrainIsAGeoTiffInRange) {
  const fs::path out = scratch() / "svf.tif";
  const BakeRun r = bake("svf --dem demo:96 --out " + out.string() + " --threads 2");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("horizons done"), std::string::npos) << "progress on stderr: " << r.err;
  auto ds = open(out);
  ASSERT_TRUE(ds);
  EXPECT_EQ(ds->GetRasterXSize(), 96);
  EXPECT_EQ(ds->GetRasterCount(), 1);  // the product only, no horizons
  EXPECT_STREQ(ds->GetRasterBand(1)->GetDescription(), "sky_view_factor");
  double gt[6];
  ASSERT_EQ(ds->GetGeoTransform(gt), CE_None);
  EXPECT_EQ(gt[1], 30.0);  // the demo terrain's 30 m cells
  double lo = 2, hi = -1;
  for (float v : band(ds.get(), 1)) {
    ASSERT_TRUE(std::isfinite(v));
    lo = std::min<double>(lo, v);
    hi = std::max<double>(hi, v);
  }
  EXPECT_GE(lo, 0.0);
  EXPECT_LE(hi, 1.0);
  EXPECT_LT(lo, 0.95);  // mountains: some texels see much less than the whole sky
}

TEST(Bake, HorizonWritesOneBandPerDirectionInDegrees) {
  const fs::path out = scratch() / "horizon.tif";
  const BakeRun r = bake("horizon --dem demo:64 --directions 8 --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.err;
  auto ds = open(out);
  ASSERT_TRUE(ds);
  ASSERT_EQ(ds->GetRasterCount(), 8);
  EXPECT_STREQ(ds->GetRasterBand(1)->GetDescription(), "azimuth=0");
  EXPECT_STREQ(ds->GetRasterBand(2)->GetDescription(), "azimuth=45");
  for (float v : band(ds.get(), 3)) {
    EXPECT_GE(v, -90.0f);
    EXPECT_LE(v, 90.0f);
  }
}


// On a plane rising eastwards with slope s (z = s x on a local grid of 10 m cells, no CRS, so
// no curvature) the terrain seen along azimuth phi rises at s sin(phi) per metre at every
// distance, so the horizon is atan(s sin phi) exactly (closed form; negative where the plane
// falls away), in degrees, in band k for azimuth k 360 / D, named "azimuth=<deg>".
TEST(Bake, HorizonBandsOfAPlaneAreItsSlopeInDegrees) {
  const fs::path dem = scratch() / "plane.tif", out = scratch() / "plane_horizon.tif";
  const double slope = 0.6, gt[6] = {0, 10, 0, 410, 0, -10};
  writeDem(dem, 41, 41, gt, 0, [&](int c, int) { return static_cast<float>(slope * 10 * c); });
  const BakeRun r = bake("horizon --dem " + dem.string() + " --directions 8 --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.err;
  auto ds = open(out);
  ASSERT_TRUE(ds);
  ASSERT_EQ(ds->GetRasterCount(), 8);
  for (int k = 0; k < 8; ++k) {
    const double az = 45.0 * k;
    EXPECT_EQ(std::string(ds->GetRasterBand(k + 1)->GetDescription()),
              "azimuth=" + std::to_string(45 * k));
    const double expected = std::atan(slope * std::sin(az * M_PI / 180)) * 180 / M_PI;
    const auto v = band(ds.get(), k + 1);
    // Texels at least 5 cells from every edge: each ray has terrain to see.
    for (int row = 5; row < 36; row += 3)
      for (int col = 5; col < 36; col += 3)
        ASSERT_NEAR(v[row * 41 + col], expected, 0.05)
            << "azimuth " << az << " at column " << col << ", row " << row;
  }
}

// The same plane on a projected grid near a UTM zone edge (zone 11 at 120.1 W, 64 N, where
// grid north lies 2.8 degrees west of true north): band "azimuth=A" is the horizon at TRUE
// azimuth A, that is at grid azimuth A - gamma, atan(s sin(A - gamma)) with gamma from
// GeographicLib; the file says its azimuths are true. Read at grid azimuths (bands that ignored
// the convergence) the values would be off by up to 1.7 degrees.
TEST(Bake, HorizonBandsOfAProjectedRasterAreForTrueAzimuths) {
  const fs::path dem = scratch() / "utm_plane.tif", out = scratch() / "utm_plane_horizon.tif";
  int zone;
  bool north;
  double x, y, gamma, k;
  GeographicLib::UTMUPS::Forward(64.0, -120.1, zone, north, x, y, gamma, k, 11);
  const double slope = 0.6, gt[6] = {x - 205, 10, 0, y + 205, 0, -10};
  writeDem(dem, 41, 41, gt, 32611, [&](int c, int) { return static_cast<float>(slope * 10 * c); });
  const BakeRun r = bake("horizon --dem " + dem.string() + " --directions 8 --no-curvature --out " +
                         out.string());
  ASSERT_EQ(r.status, 0) << r.err;
  auto ds = open(out);
  ASSERT_TRUE(ds);
  ASSERT_EQ(ds->GetRasterCount(), 8);
  ASSERT_NE(ds->GetMetadataItem("AZIMUTH_REFERENCE"), nullptr);
  EXPECT_STREQ(ds->GetMetadataItem("AZIMUTH_REFERENCE"), "true north, clockwise");
  EXPECT_LT(gamma, -2.5);
  for (int b = 0; b < 8; ++b) {
    const double az = 45.0 * b;
    EXPECT_EQ(std::string(ds->GetRasterBand(b + 1)->GetDescription()),
              "azimuth=" + std::to_string(45 * b));
    ASSERT_NE(ds->GetRasterBand(b + 1)->GetMetadataItem("AZIMUTH_DEG"), nullptr);
    EXPECT_EQ(std::string(ds->GetRasterBand(b + 1)->GetMetadataItem("AZIMUTH_DEG")),
              std::to_string(45 * b));
    const double expected = std::atan(slope * std::sin((az - gamma) * M_PI / 180)) * 180 / M_PI;
    const auto v = band(ds.get(), b + 1);
    for (int row = 5; row < 36; row += 3)
      for (int col = 5; col < 36; col += 3)
        ASSERT_NEAR(v[row * 41 + col], expected, 0.05)
            << "true azimuth " << az << " at column " << col << ", row " << row;
  }
}

// A plane 60 km wide near the same zone edge, where the convergence runs from about -3.4 to
// -2.3 degrees across the raster: every texel's bands are for its own true azimuths,
// atan(s sin(A - gamma(col, row))) with gamma from GeographicLib at that texel (one gamma for
// the whole raster, the centre's, is off by up to 0.3 degrees at the sides).
TEST(Bake, HorizonBandsFollowEachTexelsOwnConvergence) {
  const fs::path dem = scratch() / "utm_wide_plane.tif", out = scratch() / "utm_wide_plane_horizon.tif";
  int zone;
  bool north;
  double x, y, gamma0, k;
  GeographicLib::UTMUPS::Forward(64.0, -120.1, zone, north, x, y, gamma0, k, 11);
  constexpr int kW = 301, kH = 21;
  const double cell = 200, slope = 0.6, gt[6] = {x - 150 * cell, cell, 0, y + 10 * cell, 0, -cell};
  writeDem(dem, kW, kH, gt, 32611, [&](int c, int) { return static_cast<float>(slope * cell * c); });
  const BakeRun r = bake("horizon --dem " + dem.string() + " --directions 8 --no-curvature --out " +
                         out.string());
  ASSERT_EQ(r.status, 0) << r.err;
  auto ds = open(out);
  ASSERT_TRUE(ds);
  double lo = 1e9, hi = -1e9;
  for (int b = 0; b < 8; ++b) {
    const auto v = band(ds.get(), b + 1);
    for (int col = 10; col < kW - 10; col += 10) {
      const int row = 10;
      double lat, lon, g, kk;
      GeographicLib::UTMUPS::Reverse(11, true, gt[0] + cell * (col + 0.5), gt[3] - cell * (row + 0.5),
                                     lat, lon, g, kk);
      lo = std::min(lo, g), hi = std::max(hi, g);
      // Towards the plane's rise the horizon is its slope; away from it, rays leave the plane
      // at its western edge: only the directions that look uphill are compared.
      const double az = 45.0 * b;
      const double expected = std::atan(slope * std::sin((az - g) * M_PI / 180)) * 180 / M_PI;
      if (expected <= 1) continue;
      ASSERT_NEAR(v[row * kW + col], expected, 0.05)
          << "true azimuth " << az << " at column " << col << " (convergence " << g << ")";
    }
  }
  EXPECT_GT(hi - lo, 0.9) << "the raster does not span enough convergence to test";
}

// A geographic raster (WGS 84, 0.25 degree cells from 60 N to 50 N) rising eastwards by a
// fixed height per column: each row's east-west cell is its own geodesic length dx(lat), so
// the horizon looking east is atan(rise / dx(lat)), steeper in the north, where cells are
// narrower (closed form, no curvature). With the central latitude's dx for every row the
// northern and southern rows would be off by up to 2 degrees.
TEST(Bake, HorizonOfAGeographicRasterTakesEachRowsCellSize) {
  const fs::path dem = scratch() / "geo_ramp.tif", out = scratch() / "geo_ramp_horizon.tif";
  const double rise = 800, gt[6] = {10, 0.25, 0, 60, 0, -0.25};
  writeDem(dem, 41, 41, gt, 4326, [&](int c, int) { return static_cast<float>(rise * c); });
  const BakeRun r = bake("horizon --dem " + dem.string() + " --directions 8 --no-curvature --out " +
                         out.string());
  ASSERT_EQ(r.status, 0) << r.err;
  auto ds = open(out);
  ASSERT_TRUE(ds);
  const auto east = band(ds.get(), 3);  // azimuth 90
  const auto& geod = GeographicLib::Geodesic::WGS84();
  for (int row = 0; row < 41; row += 5) {
    const double lat = 60 - 0.25 * (row + 0.5);
    double dx;
    geod.Inverse(lat, 10, lat, 10.25, dx);
    const double expected = std::atan(rise / dx) * 180 / M_PI;
    for (int col = 0; col < 36; col += 7)
      ASSERT_NEAR(east[row * 41 + col], expected, 0.02) << "row " << row << ", column " << col;
  }
}

// A lightmap as half-float EXR: finite, non-negative, sunlit slopes brighter than the sky
// alone can make them; the PNG preview is written too.
TEST(Bake, LightmapExrAndPreview) {
  const fs::path out = scratch() / "lm.exr", png = scratch() / "lm.png";
  const BakeRun r = bake("lightmap --dem demo:64 --sun 135,35 --out " + out.string() +
                     " --preview " + png.string());
  ASSERT_EQ(r.status, 0) << r.err;
  Imf::RgbaInputFile in(out.c_str());
  const auto dw = in.dataWindow();
  const int w = dw.max.x - dw.min.x + 1, h = dw.max.y - dw.min.y + 1;
  ASSERT_EQ(w, 64);
  std::vector<Imf::Rgba> px(static_cast<std::size_t>(w) * h);
  in.setFrameBuffer(px.data() - dw.min.x - dw.min.y * w, 1, w);
  in.readPixels(dw.min.y, dw.max.y);
  float brightest = 0;
  for (const auto& p : px) {
    ASSERT_TRUE(std::isfinite(static_cast<float>(p.g)));
    EXPECT_GE(static_cast<float>(p.g), 0.0f);
    brightest = std::max(brightest, static_cast<float>(p.g));
  }
  EXPECT_GT(brightest, 400.0f);  // direct sun at 35 degrees on slopes facing it
  auto preview = open(png);
  ASSERT_TRUE(preview);
  EXPECT_EQ(preview->GetRasterCount(), 3);
}

// Georeferencing and nodata survive: a small GeoTIFF in UTM with a void goes in, the SVF
// comes out with the same geotransform and CRS, the void as nodata and its neighbours finite.
TEST(Bake, KeepsGeoreferencingAndVoids) {
  GDALAllRegister();
  const fs::path in = scratch() / "utm.tif", out = scratch() / "utm_svf.tif";
  {
    GDALDriver* drv = GetGDALDriverManager()->GetDriverByName("GTiff");
    std::unique_ptr<GDALDataset, Closer> ds(drv->Create(in.c_str(), 40, 30, 1, GDT_Float32,
                                                        nullptr));
    double gt[6] = {400000, 25, 0, 3800000, 0, -25};
    ds->SetGeoTransform(gt);
    OGRSpatialReference srs;
    srs.importFromEPSG(32611);
    ds->SetSpatialRef(&srs);
    std::vector<float> h(40 * 30);
    for (int r = 0; r < 30; ++r)
      for (int c = 0; c < 40; ++c) h[r * 40 + c] = static_cast<float>(500 + 80 * std::sin(c * 0.3));
    h[15 * 40 + 20] = -32768;
    ds->GetRasterBand(1)->SetNoDataValue(-32768);
    ASSERT_EQ(ds->GetRasterBand(1)->RasterIO(GF_Write, 0, 0, 40, 30, h.data(), 40, 30,
                                             GDT_Float32, 0, 0),
              CE_None);
  }
  const BakeRun r = bake("svf --dem " + in.string() + " --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("curvature on"), std::string::npos) << "CRS turns curvature on";
  auto ds = open(out);
  ASSERT_TRUE(ds);
  double gt[6];
  ds->GetGeoTransform(gt);
  EXPECT_EQ(gt[0], 400000);
  EXPECT_EQ(gt[5], -25);
  ASSERT_NE(ds->GetSpatialRef(), nullptr);
  EXPECT_STREQ(ds->GetSpatialRef()->GetAuthorityCode(nullptr), "32611");
  int has = 0;
  const double nodata = ds->GetRasterBand(1)->GetNoDataValue(&has);
  ASSERT_TRUE(has);
  const auto v = band(ds.get(), 1);
  EXPECT_EQ(v[15 * 40 + 20], static_cast<float>(nodata));
  for (int i : {15 * 40 + 19, 15 * 40 + 21, 14 * 40 + 20, 16 * 40 + 20}) {
    EXPECT_GE(v[i], 0.0f);
    EXPECT_LE(v[i], 1.0f);
  }
}

// A real DEM (skipped outside CI when the shared data are absent): the output grid is the input's.
TEST(Bake, RealDemKeepsItsGrid) {
  const fs::path dem = terralux::test::requireDem("bigtujunga_utm11_30m.tif");
  if (dem.empty()) return;
  const fs::path out = scratch() / "bigtujunga_svf.tif";
  const BakeRun r = bake("svf --dem " + dem.string() + " --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.err;
  auto src = open(dem), dst = open(out);
  ASSERT_TRUE(src && dst);
  double a[6], b[6];
  src->GetGeoTransform(a);
  dst->GetGeoTransform(b);
  for (int i = 0; i < 6; ++i) EXPECT_DOUBLE_EQ(a[i], b[i]);
  EXPECT_EQ(src->GetRasterXSize(), dst->GetRasterXSize());
  EXPECT_TRUE(src->GetSpatialRef()->IsSame(dst->GetSpatialRef()));
}

// terralux-bake sun prints one JSON object (docs/design.md's contract), here for SPA's example.
TEST(Bake, SunPrintsJson) {
  const fs::path out = scratch() / "sun.json";
  const std::string cmd = std::string(TERRALUX_BAKE) +
                          " sun --time 2003-10-17T12:30:30-07:00 --lat 39.742476 --lon -105.1786"
                          " --height 1830.14 --pressure 820 --temperature 11 --delta-t 67 > " +
                          out.string();
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  std::ifstream in(out);
  std::string json((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  for (const char* key : {"\"azimuth_deg\": 194.34", "\"zenith_deg\": 50.11", "\"elevation_deg\"",
                          "\"sunrise\": \"2003-10-17T13:12", "\"sunset\": \"2003-10-18T00:1"})
    EXPECT_NE(json.find(key), std::string::npos) << key << " in " << json;
}

// --time is the sun at the raster's centre at that instant: on a geographic DEM centred on
// NREL SPA's published example (docs/design.md: 2003-10-17 12:30:30 UTC-7 at 39.742476 N,
// 105.1786 W; topocentric azimuth 194.34024, zenith 50.11162 degrees, SPA's stated
// uncertainty 0.0003 degrees) the shadow map of `--time` is that of `--sun` with SPA's angles.
// The tool observes at sea level and standard pressure where SPA has 1830 m and 820 mbar:
// refraction at 40 degrees differs by 0.004 degrees, parallax by less, so the echoed angles
// are held to 0.01 degrees and the two maps to 0.002 on average (a disc of radius 0.27
// degrees moves the visible fraction by at most 0.03 for 0.01 degrees).
TEST(Bake, TimeGivesTheSunOfSpasExample) {
  const fs::path dem = scratch() / "golden.tif", byTime = scratch() / "golden_time.tif",
                 bySun = scratch() / "golden_sun.tif";
  const int n = 81;
  const double cell = 0.0003;  // degrees: about 33 m north-south, 26 m east-west
  const double gt[6] = {-105.1786 - cell * n / 2, cell, 0, 39.742476 + cell * n / 2, 0, -cell};
  writeDem(dem, n, n, gt, 4326, [](int c, int r) {
    return static_cast<float>(1800 + 300 * std::sin(c * 0.4) * std::cos(r * 0.3));
  });
  const BakeRun t = bake("shadow --dem " + dem.string() +
                         " --time 2003-10-17T12:30:30-07:00 --out " + byTime.string());
  ASSERT_EQ(t.status, 0) << t.err;
  double az = 0, el = 0;
  const auto at = t.err.find(": azimuth ");
  ASSERT_NE(at, std::string::npos) << t.err;
  ASSERT_EQ(std::sscanf(t.err.c_str() + at, ": azimuth %lf, elevation %lf", &az, &el), 2) << t.err;
  EXPECT_NEAR(az, 194.34024, 0.01) << t.err;
  EXPECT_NEAR(el, 90 - 50.11162, 0.01) << t.err;
  const BakeRun s =
      bake("shadow --dem " + dem.string() + " --sun 194.34024,39.88838 --out " + bySun.string());
  ASSERT_EQ(s.status, 0) << s.err;
  auto a = open(byTime), b = open(bySun);
  ASSERT_TRUE(a && b);
  const auto va = band(a.get(), 1), vb = band(b.get(), 1);
  double sum = 0, lit = 0, worst = 0;
  for (std::size_t i = 0; i < va.size(); ++i) {
    sum += std::fabs(va[i] - vb[i]);
    worst = std::max<double>(worst, std::fabs(va[i] - vb[i]));
    lit += vb[i];
  }
  std::printf(
      "SPA's example: azimuth %.5f, elevation %.5f; shadow maps differ by %.5f on "
      "average, %.4f at most, sunlit fraction %.2f\n",
      az, el, sum / va.size(), worst, lit / va.size());
  EXPECT_GT(lit, 0.2 * va.size());  // the scene has sun in it ...
  EXPECT_LT(lit, 0.9 * va.size());  // ... and shadows
  EXPECT_LT(sum / va.size(), 0.002);
  EXPECT_LT(worst, 0.05);
}

// --time on a georeferenced raster takes the sun at the raster's centre.
TEST(Bake, TimeOnARealDem) {
  const fs::path dem = terralux::test::requireDem("bigtujunga_utm11_30m.tif");
  if (dem.empty()) return;
  const fs::path out = scratch() / "tujunga_shadow.tif";
  const BakeRun r = bake("shadow --dem " + dem.string() + " --time 2024-12-21T16:30:00Z --out " +
                         out.string());
  ASSERT_EQ(r.status, 0) << r.err;
  // 08:30 PST at 34.3 N in December: the sun low in the south-east.
  EXPECT_NE(r.err.find("sun at 2024-12-21T16:30:00Z over 34."), std::string::npos) << r.err;
  // The shadow is the one of that sun over the raster's centre: its latitude and longitude
  // from GeographicLib (UTM 11N to WGS 84), the sun from `terralux-bake sun` there, then the
  // shadow of --sun AZ,EL; equal to the printed precision of the angles (1e-6 degrees).
  auto ds = open(dem);
  ASSERT_TRUE(ds);
  double gt[6];
  ds->GetGeoTransform(gt);
  double lat, lon, gamma, k;
  GeographicLib::UTMUPS::Reverse(11, true, gt[0] + gt[1] * ds->GetRasterXSize() / 2.0,
                                 gt[3] + gt[5] * ds->GetRasterYSize() / 2.0, lat, lon, gamma, k);
  const fs::path json = scratch() / "sun.json";
  ASSERT_EQ(std::system((std::string(TERRALUX_BAKE) + " sun --time 2024-12-21T16:30:00Z --lat " +
                         std::to_string(lat) + " --lon " + std::to_string(lon) + " > " + json.string())
                            .c_str()),
            0);
  std::ifstream in(json);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  auto field = [&](const std::string& name) {
    const auto at = text.find("\"" + name + "\": ");
    return std::stod(text.substr(at + name.size() + 4));
  };
  const double az = field("azimuth_deg"), el = field("elevation_deg");
  EXPECT_GT(el, 5);  // low, so that the mountains cast shadows
  EXPECT_LT(el, 25);
  const fs::path bySun = scratch() / "tujunga_shadow_sun.tif";
  char sun[64];
  std::snprintf(sun, sizeof sun, "%.6f,%.6f", az, el);
  const BakeRun s = bake("shadow --dem " + dem.string() + " --sun " + sun + " --out " + bySun.string());
  ASSERT_EQ(s.status, 0) << s.err;
  auto a = open(out), b = open(bySun);
  const auto va = band(a.get(), 1), vb = band(b.get(), 1);
  ASSERT_EQ(va.size(), vb.size());
  double worst = 0, shaded = 0;
  for (std::size_t i = 0; i < va.size(); ++i) {
    if (va[i] == -9999.0f || vb[i] == -9999.0f) continue;
    worst = std::max(worst, std::fabs(double(va[i]) - vb[i]));
    shaded += va[i] < 0.5;
  }
  EXPECT_LT(worst, 1e-3) << "the --time shadow is not the shadow of its sun";
  EXPECT_GT(shaded, 0) << "no texel in shadow: the scene tests nothing";
}

// Runs that must fail: one line naming the problem, a non-zero exit, no output file.
TEST(Bake, BadArgumentsFailWithAClearMessage) {
  const std::string out = (scratch() / "never.tif").string();
  struct Case {
    std::string args, message;
  };
  const std::vector<Case> cases = {
      {"svf --dem demo:32 --out " + out + " --directions 3", "at least 4 directions"},
      {"svf --dem demo:32 --out " + out + " --method raytrace", "known: reference, sweep"},
      {"svf --dem /nonexistent.tif --out " + out, "no such file"},
      {"svf --dem demo:32 --out " + out + " --bogus", "unknown option --bogus"},
      {"shadow --dem demo:32 --out " + out, "--sun AZ,EL (or --time) is required"},
      {"shadow --dem demo:32 --out " + out + " --time 2024-06-21T10:00Z", "needs a georeferenced"},
      {"sun --time 2024-06-21T10:00 --lat 46 --lon 8", "needs a UTC offset"},
      {"sun --time 2024-06-21T10:00Z --lat 95 --lon 8", "latitude"},
      {"shadow --dem demo:32 --out " + out + " --sun 180", "needs 2 comma-separated"},
      {"lightmap --dem demo:32 --out " + out + " --sun 180,95", "elevation"},
      {"lightmap --dem demo:32 --out " + out + " --albedo 2", "albedo"},
      {"lightmap --dem demo:32 --out " + out + " --sky cloudy", "unknown sky model"},
      {"svf --dem demo:32 --out " + out + " --max-distance -1", "max distance"},
      {"relight --dem demo:32 --out " + out, "unknown command"},
      {"svf --dem demo:32", "--out is required"},
      {"svf --dem demo:32 --out " + out + " --co COMPRESS=FOO", "unexpected value for COMPRESS"},
      {"svf --dem demo:32 --out " + out + " --co NOSUCHKEY=1", "does not support creation option"},
      {"svf --dem demo:32 --out " + out + " --co ZSTD", "is not KEY=VALUE"},
      {"svf --dem demo:32 --out " + out + " --format PNG", "unknown output format"},
      // Outputs are checked before the input is read: a DEM that is not there is not named.
      {"svf --dem /nonexistent.tif --out " + out + ".exr", "write .tif or .png"},
      {"horizon --dem /nonexistent.tif --out " + out + ".png", "use .tif"},
      {"svf --dem /nonexistent.tif --out /nonexistent/svf.tif", "the folder /nonexistent does not exist"},
      {"svf --dem /nonexistent.tif --out " + out + " --preview /nonexistent/p.png",
       "--preview: /nonexistent/p.png: the folder /nonexistent does not exist"},
      {"svf --dem /nonexistent.tif --out " + out + " --preview " + out + ".jpg", "is a .png"},
  };
  for (const auto& c : cases) {
    const BakeRun r = bake(c.args);
    EXPECT_EQ(r.status, 1) << c.args;  // exit 1, whatever it was (docs/terralux-bake.md)
    EXPECT_NE(r.err.find(c.message), std::string::npos) << c.args << "\n got: " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << "one line: " << r.err;
    EXPECT_FALSE(fs::exists(out)) << c.args;
  }
  // A preview that cannot be written after the work (a folder where its file would go): the
  // main output is not left behind either.
  const fs::path blocked = scratch() / "blocked.png";
  fs::create_directories(blocked / "inside");
  const BakeRun p = bake("svf --dem demo:32 --out " + out + " --preview " + blocked.string());
  EXPECT_NE(p.status, 0) << p.err;
  EXPECT_FALSE(fs::exists(out)) << "the main output outlived its failed preview";
  // A file GDAL cannot read.
  const fs::path junk = scratch() / "junk.tif";
  std::ofstream(junk) << "not a raster";
  const BakeRun r = bake("svf --dem " + junk.string() + " --out " + out);
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.err.find("cannot open as a raster"), std::string::npos) << r.err;
}

}  // namespace

namespace {

// The globe's northern 400 rows (globe.tif, wraps) and the 200 columns about its antimeridian
// as a raster that does not wrap (middle.tif), in a fresh directory.
constexpr int kMiddle = 200, kGlobeRows = 400;
fs::path writeGlobeAndMiddle() {
  using terralux::test::globeHeight;
  using terralux::test::kGlobeWidth;
  const fs::path dir = scratch();
  const double gt[6] = {-180, 0.1, 0, 90, 0, -0.1}, middleGt[6] = {170, 0.1, 0, 90, 0, -0.1};
  writeDem(dir / "globe.tif", kGlobeWidth, kGlobeRows, gt, 4326,
           [](int c, int r) { return globeHeight(c, r); });
  writeDem(dir / "middle.tif", kMiddle, kGlobeRows, middleGt, 4326,
           [](int c, int r) { return globeHeight((kGlobeWidth - kMiddle / 2 + c) % kGlobeWidth, r); });
  return dir;
}

// `command` with `options` baked on both rasters of writeGlobeAndMiddle: the first `bands`
// bands of each output into out[0] (the globe, which says it wraps) and out[1] (the middle).
void bakeGlobeAndMiddle(const fs::path& dir, const std::string& command,
                        const std::string& options, int bands,
                        std::vector<std::vector<float>> (&out)[2]) {
  for (int i = 0; i < 2; ++i) {
    const std::string name = i == 0 ? "globe" : "middle";
    const fs::path written = dir / (name + "_" + command + ".tif");
    const BakeRun r = bake(command + " --dem " + (dir / (name + ".tif")).string() + " --out " +
                           written.string() + " " + options);
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_EQ(r.err.find("wraps east-west") != std::string::npos, i == 0) << r.err;
    auto ds = open(written);
    ASSERT_TRUE(ds);
    for (int b = 1; b <= bands; ++b) out[i].push_back(band(ds.get(), b));
  }
}

}  // namespace

// A global raster (globe_terrain.h, 0.1 degree, longitudes -180 to 180) closes east-west:
// lightmap texels either side of the antimeridian are those of the same columns in the middle
// of a raster that does not wrap (the globe's 200 columns from 170 E to 170 W, contiguous), and
// its row at 89.95 N, where a cell is 10 m east-west and 11 km north-south, is finite and
// bounded. The globe's northern 40 degrees (3600 x 400, with its mountains at 60 N and 89.6 N)
// keep it fast under ASan, with four directions, rays of 100 km (9 columns; the
// interreflection window is 16) and one knot per factor 4 of cell size; engine_tests'
// EastWestWrap test takes the whole 3600 x 1800. The two are compared on the rows where the
// middle raster holds every ray's 100 km (100 columns of 11.1 km cos(lat): 84.8 N and south):
// nearer the pole the sun's own ray (80 degrees) runs along its row for thousands of columns,
// past the middle raster's edges, and sees the mountains at 89.6 N that only the globe has.
TEST(Bake, GlobalRasterLightmapIsContinuousAcrossTheAntimeridian) {
  using terralux::test::kGlobeWidth;
  const fs::path dir = writeGlobeAndMiddle();
  std::vector<std::vector<float>> light[2];
  bakeGlobeAndMiddle(dir, "lightmap",
                     "--directions 4 --max-distance 100000 --latitude-tolerance 1"
                     " --sun 80,15 --sky uniform --threads 2",
                     3, light);
  ASSERT_FALSE(HasFatalFailure());
  auto at = [](const std::vector<float>& v, int width, int c, int r) {
    return v[static_cast<std::size_t>(r) * width + c];
  };
  double worst = 0, seam = 0;
  for (int b = 0; b < 3; ++b)
    for (int r = 0; r < kGlobeRows; ++r) {
      const double lat = 90 - 0.1 * (r + 0.5);
      const bool held = 100 * 0.1 * 111195 * std::cos(lat * M_PI / 180) >= 100000;
      for (int dc = -20; dc < 20 && held; ++dc) {
        const int c = (dc + kGlobeWidth) % kGlobeWidth;
        const double a = at(light[0][b], kGlobeWidth, c, r);
        const double m = at(light[1][b], kMiddle, kMiddle / 2 + dc, r);
        ASSERT_TRUE(std::isfinite(a)) << "band " << b << " column " << c << " row " << r;
        worst = std::max(worst, std::fabs(a - m) / std::max(1.0, std::fabs(m)));
      }
      seam = std::max(seam, std::fabs(double(at(light[0][b], kGlobeWidth, 0, r)) -
                                      at(light[0][b], kGlobeWidth, kGlobeWidth - 1, r)));
    }
  std::printf("lightmap at the seam against the raster's middle: largest relative difference %.3g\n",
              worst);
  EXPECT_LT(worst, 1e-4);
  EXPECT_GT(seam, 1.0) << "the seam's columns are lit alike: the scene does not test it";
  // The row at 89.95 N (and the last, 50.05 N), every column: finite, within what sun and sky
  // can give.
  for (int r : {0, kGlobeRows - 1})
    for (int b = 0; b < 3; ++b)
      for (int c = 0; c < kGlobeWidth; ++c) {
        const float v = at(light[0][b], kGlobeWidth, c, r);
        ASSERT_TRUE(std::isfinite(v) && v >= 0 && v < 3000) << v << " at row " << r << " column " << c;
      }
}

// The same scene's sky view factor (`svf`, which takes its normals across the seam and its
// horizons from the sweep around the globe): either side of the antimeridian, the texels of
// the same columns in the middle of the raster that does not wrap.
TEST(Bake, GlobalRasterSkyViewFactorIsContinuousAcrossTheAntimeridian) {
  using terralux::test::kGlobeWidth;
  const fs::path dir = writeGlobeAndMiddle();
  std::vector<std::vector<float>> bands[2];
  bakeGlobeAndMiddle(dir, "svf",
                     "--directions 4 --max-distance 100000 --latitude-tolerance 1 --threads 2", 1,
                     bands);
  ASSERT_FALSE(HasFatalFailure());
  const std::vector<float>* svf[2] = {&bands[0][0], &bands[1][0]};
  auto at = [](const std::vector<float>& v, int width, int c, int r) {
    return v[static_cast<std::size_t>(r) * width + c];
  };
  double worst = 0, seam = 0;
  for (int r = 0; r < kGlobeRows; ++r) {
    const double lat = 90 - 0.1 * (r + 0.5);
    if (100 * 0.1 * 111195 * std::cos(lat * M_PI / 180) < 100000) continue;  // as above
    for (int dc = -20; dc < 20; ++dc) {
      const int c = (dc + kGlobeWidth) % kGlobeWidth;
      const double g = at(*svf[0], kGlobeWidth, c, r);
      const double m = at(*svf[1], kMiddle, kMiddle / 2 + dc, r);
      ASSERT_TRUE(std::isfinite(g)) << "column " << c << " row " << r;
      worst = std::max(worst, std::fabs(g - m));
    }
    seam = std::max(seam, std::fabs(double(at(*svf[0], kGlobeWidth, 0, r)) -
                                    at(*svf[0], kGlobeWidth, kGlobeWidth - 1, r)));
  }
  std::printf("sky view factor at the seam against the raster's middle: largest difference %.3g,"
              " seam's columns apart by up to %.3g\n", worst, seam);
  EXPECT_LT(worst, 1e-6);
  EXPECT_GT(seam, 1e-5) << "the seam's columns see alike: the scene does not test it";
}
