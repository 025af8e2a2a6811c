// terralux-bake on rasters whose georeferencing is unusual but valid (south up, east to
// west, a global grid that repeats its edge column) or wrong (off the globe, not finite):
// the first bake as the usual file of the same ground does, the others are refused naming
// what is wrong.
#include <ImfRgbaFile.h>
#include <gdal_priv.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "engine/terrain_generator.h"
#include "globe_terrain.h"
#include "test_rasters.h"
#include "tools/bake_run.h"

namespace {

namespace fs = std::filesystem;
using namespace terralux::test;

// A fractal with voids on a UTM 11N grid near the zone's western edge (convergence about
// -2 degrees), as north.tif and in `order` as other.tif.
void writeOrders(const fs::path& dir, RasterOrder order) {
  terralux::TerrainSpec spec;
  spec.width = 160;
  spec.height = 120;
  spec.seed = 9;
  spec.cell_size = 30;
  const terralux::Heightfield f = terralux::generateTerrain(spec);
  std::vector<float> h(f.heights().begin(), f.heights().end());
  for (int i = 0; i < 60; ++i) h[static_cast<std::size_t>(i * 29 % 120) * 160 + i * 13 % 160] = NAN;
  const std::array<double, 6> gt = {230000, 30, 0, 7100000, 0, -30};
  writeRaster(dir / "north.tif", 160, 120, h, gt, 32611);
  writeRaster(dir / "other.tif", 160, 120, h, gt, 32611, order);
}

std::array<double, 6> geotransform(GDALDataset* ds) {
  std::array<double, 6> g{};
  ds->GetGeoTransform(g.data());
  return g;
}

// Horizons and sky view factor of a south-up file (positive y pixel size) and of an
// east-to-west one are the north-up file's, pixel for pixel once turned back, with the same
// band labels; each output keeps its input's own geotransform. Read as it lay, the south-up
// file was mirrored: the band labelled azimuth=90 held the western horizon (11.6 degrees
// mean difference on bigtujunga).
TEST(BakeGeoref, SouthUpAndEastToWestRastersBakeAsTheirNorthUpGround) {
  for (const RasterOrder order : {RasterOrder::kSouthUp, RasterOrder::kEastToWest}) {
    const fs::path dir = scratch() / (order == RasterOrder::kSouthUp ? "south" : "west");
    fs::create_directories(dir);
    writeOrders(dir, order);
    for (const std::string command : {"horizon --directions 8", "svf --directions 8"}) {
      std::vector<std::vector<float>> bands[2];
      std::vector<std::string> labels[2];
      for (int i = 0; i < 2; ++i) {
        const std::string name = i == 0 ? "north" : "other";
        const fs::path written = dir / (name + "-" + command.substr(0, 3) + ".tif");
        const BakeRun r = bake(command + " --dem " + (dir / (name + ".tif")).string() +
                               " --out " + written.string() + " --threads 2");
        ASSERT_EQ(r.status, 0) << r.err;
        auto out = open(written), in = open(dir / (name + ".tif"));
        ASSERT_TRUE(out && in);
        EXPECT_EQ(geotransform(out.get()), geotransform(in.get())) << name << " " << command;
        for (int b = 1; b <= out->GetRasterCount(); ++b) {
          std::vector<float> v = band(out.get(), b);
          if (i == 1 && order == RasterOrder::kSouthUp) v = rowsReversed(v, 160, 120);
          if (i == 1 && order == RasterOrder::kEastToWest) v = columnsReversed(v, 160, 120);
          bands[i].push_back(std::move(v));
          labels[i].push_back(out->GetRasterBand(b)->GetDescription());
        }
      }
      ASSERT_EQ(bands[0].size(), bands[1].size());
      EXPECT_EQ(labels[0], labels[1]);
      for (std::size_t b = 0; b < bands[0].size(); ++b) {
        int differ = 0;
        for (std::size_t j = 0; j < bands[0][b].size(); ++j) differ += bands[0][b][j] != bands[1][b][j];
        EXPECT_EQ(differ, 0) << command << ", band " << b + 1 << " (" << labels[0][b] << ")"
                             << (order == RasterOrder::kSouthUp ? ", south up" : ", east to west");
      }
    }
  }
}

// Off the globe: one line naming the problem, exit 1, no output.
TEST(BakeGeoref, GeoreferencingOffTheGlobeIsRefused) {
  const fs::path dir = scratch();
  const std::vector<float> flat(40 * 30, 100.0f);
  writeRaster(dir / "past-pole.tif", 40, 30, flat, {8, 0.1, 0, 95, 0, -0.1}, 4326);
  writeRaster(dir / "nan.tif", 40, 30, flat, {NAN, 0.1, 0, 45, 0, -0.1}, 4326);
  for (const auto& [file, words] : {std::pair{"past-pole.tif", "past the poles"},
                                    std::pair{"nan.tif", "not finite"}}) {
    const fs::path out = dir / (std::string(file) + ".svf.tif");
    const BakeRun r = bake("svf --dem " + (dir / file).string() + " --out " + out.string());
    EXPECT_EQ(r.status, 1) << file << ": " << r.err;
    EXPECT_NE(r.err.find(words), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(out)) << file;
  }
}

// A 0.1-degree global grid of 3601 columns whose last repeats the first closes east-west as
// the 3600-column grid does: the same sky view factor in every column, and the repeat written
// back equal to column 0. (Not wrapped, the two copies of the meridian differed by 0.085.)
TEST(BakeGeoref, AGlobalGridRepeatingItsEdgeColumnWraps) {
  constexpr int kRows = 200;  // 90 N to 70 N: the mountains at 89.6 N and the sea around
  const fs::path dir = scratch();
  std::vector<float> plain(static_cast<std::size_t>(kGlobeWidth) * kRows),
      repeated(static_cast<std::size_t>(kGlobeWidth + 1) * kRows);
  for (int r = 0; r < kRows; ++r) {
    for (int c = 0; c < kGlobeWidth; ++c)
      plain[static_cast<std::size_t>(r) * kGlobeWidth + c] =
          repeated[static_cast<std::size_t>(r) * (kGlobeWidth + 1) + c] = globeHeight(c, r, 1800);
    repeated[static_cast<std::size_t>(r) * (kGlobeWidth + 1) + kGlobeWidth] =
        repeated[static_cast<std::size_t>(r) * (kGlobeWidth + 1)];
  }
  writeRaster(dir / "plain.tif", kGlobeWidth, kRows, plain, {-180, 0.1, 0, 90, 0, -0.1}, 4326);
  writeRaster(dir / "repeated.tif", kGlobeWidth + 1, kRows, repeated, {-180, 0.1, 0, 90, 0, -0.1},
              4326);
  std::vector<float> svf[2];
  for (int i = 0; i < 2; ++i) {
    const std::string name = i == 0 ? "plain" : "repeated";
    const fs::path out = dir / (name + "-svf.tif");
    const BakeRun r = bake("svf --dem " + (dir / (name + ".tif")).string() + " --out " +
                           out.string() + " --directions 8 --max-distance 50000 --threads 2");
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_NE(r.err.find("wraps east-west"), std::string::npos) << name << ": " << r.err;
    auto ds = open(out);
    ASSERT_TRUE(ds);
    ASSERT_EQ(ds->GetRasterXSize(), i == 0 ? kGlobeWidth : kGlobeWidth + 1);
    svf[i] = band(ds.get(), 1);
  }
  int differ = 0, repeatDiffers = 0;
  for (int r = 0; r < kRows; ++r) {
    const float* a = svf[0].data() + static_cast<std::size_t>(r) * kGlobeWidth;
    const float* b = svf[1].data() + static_cast<std::size_t>(r) * (kGlobeWidth + 1);
    for (int c = 0; c < kGlobeWidth; ++c) differ += a[c] != b[c];
    repeatDiffers += b[kGlobeWidth] != b[0];
  }
  EXPECT_EQ(differ, 0);
  EXPECT_EQ(repeatDiffers, 0);
}

// Voids in every output format (docs/terralux-bake.md: -9999 in GeoTIFF, NaN in EXR, 0 in
// PNG), exactly at the DEM's voids: a lightmap, an SVF and a shadow of a fractal with a disc and
// single samples of nodata.
TEST(BakeGeoref, VoidsAreNodataInEveryFormatExactlyWhereTheDemHasThem) {
  constexpr int kW = 90, kH = 70;
  terralux::TerrainSpec spec;
  spec.width = kW;
  spec.height = kH;
  spec.seed = 4;
  const terralux::Heightfield f = terralux::generateTerrain(spec);
  std::vector<float> h(f.heights().begin(), f.heights().end());
  std::vector<bool> isVoid(h.size());
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x)
      if ((x - 30) * (x - 30) + (y - 35) * (y - 35) <= 25 || (x * 7 + y * 3) % 97 == 0)
        h[std::size_t(y) * kW + x] = NAN, isVoid[std::size_t(y) * kW + x] = true;
  const fs::path dir = scratch() / "voids";
  fs::create_directories(dir);
  writeRaster(dir / "dem.tif", kW, kH, h, {0, 30, 0, 0, 0, -30}, 0);
  const std::string dem = (dir / "dem.tif").string();
  for (const std::string out : {"lm.tif", "lm.exr", "lm.png", "svf.tif", "svf.png", "shadow.tif"}) {
    const std::string command = out.rfind("lm", 0) == 0 ? "lightmap --sun 135,30" :
                                out.rfind("svf", 0) == 0 ? "svf" : "shadow --sun 135,30";
    const BakeRun r = bake(command + " --dem " + dem + " --out " + (dir / out).string());
    ASSERT_EQ(r.status, 0) << out << ": " << r.err;
    std::vector<float> v;  // the first channel, as written
    if (out.ends_with(".exr")) {
      Imf::RgbaInputFile in((dir / out).c_str());
      const Imath::Box2i dw = in.dataWindow();
      ASSERT_EQ(dw.max.x - dw.min.x + 1, kW);
      std::vector<Imf::Rgba> px(std::size_t(kW) * kH);
      in.setFrameBuffer(px.data() - dw.min.x - dw.min.y * kW, 1, kW);
      in.readPixels(dw.min.y, dw.max.y);
      for (const Imf::Rgba& p : px) v.push_back(p.r);
    } else {
      auto ds = open(dir / out);
      ASSERT_TRUE(ds);
      v = band(ds.get(), 1);
    }
    ASSERT_EQ(v.size(), h.size()) << out;
    int wrong = 0, zeroElsewhere = 0;
    for (std::size_t i = 0; i < v.size(); ++i) {
      const bool nodata = out.ends_with(".exr") ? std::isnan(v[i])
                          : out.ends_with(".png") ? v[i] == 0
                                                  : v[i] == -9999.0f;
      if (out.ends_with(".png") && !isVoid[i]) zeroElsewhere += v[i] == 0;
      else wrong += nodata != isVoid[i];
    }
    EXPECT_EQ(wrong, 0) << out << ": samples whose nodata is not the DEM's void";
    EXPECT_LT(zeroElsewhere, static_cast<int>(v.size()) / 50) << out << ": black where there is data";
    if (out.ends_with(".png"))  // every void black
      for (std::size_t i = 0; i < v.size(); ++i)
        if (isVoid[i]) {
          ASSERT_EQ(v[i], 0) << out << " at " << i;
        }
  }
}

}  // namespace
