// terralux-bake run as a user would, its files read back with GDAL and OpenEXR; and the runs
// that must fail, with their messages.
#include <ImfInputFile.h>
#include <ImfRgbaFile.h>
#include <gdal_priv.h>
#include <gtest/gtest.h>

#include "dem_path.h"
#include "scratch_dir.h"

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>

namespace {

namespace fs = std::filesystem;

struct BakeRun {
  int status;
  std::string err;
};

fs::path scratch() { return terralux::test::scratchDir("terralux-bake-test-"); }

BakeRun bake(const std::string& args) {
  const fs::path errFile = scratch() / "stderr.txt";
  const std::string cmd = std::string(TERRALUX_BAKE) + " " + args + " 2>" + errFile.string();
  const int raw = std::system(cmd.c_str());
  std::ifstream in(errFile);
  std::stringstream ss;
  ss << in.rdbuf();
  return {WIFEXITED(raw) ? WEXITSTATUS(raw) : -1, ss.str()};
}

struct Closer {
  void operator()(GDALDataset* d) const { GDALClose(d); }
};
std::unique_ptr<GDALDataset, Closer> open(const fs::path& p) {
  GDALAllRegister();
  return std::unique_ptr<GDALDataset, Closer>(
      static_cast<GDALDataset*>(GDALOpen(p.c_str(), GA_ReadOnly)));
}

std::vector<float> band(GDALDataset* ds, int b) {
  const int w = ds->GetRasterXSize(), h = ds->GetRasterYSize();
  std::vector<float> v(static_cast<std::size_t>(w) * h);
  EXPECT_EQ(ds->GetRasterBand(b)->RasterIO(GF_Read, 0, 0, w, h, v.data(), w, h, GDT_Float32, 0,
                                           0),
            CE_None);
  return v;
}

TEST(Bake, SvfOfTheDemoTerrainIsAGeoTiffInRange) {
  const fs::path out = scratch() / "svf.tif";
  const BakeRun r = bake("svf --dem demo:96 --out " + out.string() + " --threads 2");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("horizons done"), std::string::npos) << "progress on stderr: " << r.err;
  auto ds = open(out);
  ASSERT_TRUE(ds);
  EXPECT_EQ(ds->GetRasterXSize(), 96);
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

// terralux-bake sun prints one JSON object (DESIGN.md's contract), here for SPA's example.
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

// --time on a georeferenced raster takes the sun at the raster's centre.
TEST(Bake, TimeOnARealDem) {
  const fs::path dem = terralux::test::requireDem("bigtujunga_utm11_30m.tif");
  if (dem.empty()) return;
  const fs::path out = scratch() / "tujunga_shadow.tif";
  const BakeRun r = bake("shadow --dem " + dem.string() + " --time 2024-06-21T20:00:00Z --out " +
                         out.string());
  ASSERT_EQ(r.status, 0) << r.err;
  // 13:00 PDT at 34.3 N in June: the sun stands high in the south.
  EXPECT_NE(r.err.find("sun at 2024-06-21T20:00:00Z over 34."), std::string::npos) << r.err;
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
  };
  for (const auto& c : cases) {
    const BakeRun r = bake(c.args);
    EXPECT_NE(r.status, 0) << c.args;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << c.args << "\n got: " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << "one line: " << r.err;
    EXPECT_FALSE(fs::exists(out)) << c.args;
  }
  // A file GDAL cannot read.
  const fs::path junk = scratch() / "junk.tif";
  std::ofstream(junk) << "not a raster";
  const BakeRun r = bake("svf --dem " + junk.string() + " --out " + out);
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.err.find("cannot open as a raster"), std::string::npos) << r.err;
}

}  // namespace
