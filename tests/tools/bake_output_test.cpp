// terralux-bake's outputs: the codec and its options, COG, and the streamed writes.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "test_rasters.h"
#include "tools/bake_run.h"

namespace {

namespace fs = std::filesystem;
using namespace terralux::test;

// The default codec, and --co replacing it key by key as gdal_translate -co would.
TEST(Bake, CreationOptionsReachTheFile) {
  const fs::path plain = scratch() / "plain.tif", lzw = scratch() / "lzw.tif";
  BakeRun r = bake("horizon --dem demo:64 --directions 4 --out " + plain.string());
  ASSERT_EQ(r.status, 0) << r.err;
  r = bake("horizon --dem demo:64 --directions 4 --co COMPRESS=LZW --co PREDICTOR=2 --out " +
           lzw.string());
  ASSERT_EQ(r.status, 0) << r.err;
  auto a = open(plain), b = open(lzw);
  ASSERT_TRUE(a && b);
  EXPECT_EQ(imageStructure(a.get(), "COMPRESSION"), "ZSTD");
  EXPECT_EQ(imageStructure(a.get(), "PREDICTOR"), "3");
  EXPECT_EQ(imageStructure(a.get(), "INTERLEAVE"), "BAND");
  EXPECT_EQ(imageStructure(b.get(), "COMPRESSION"), "LZW");
  EXPECT_EQ(imageStructure(b.get(), "PREDICTOR"), "2");
  EXPECT_EQ(band(a.get(), 2), band(b.get(), 2));  // lossless either way
}

// --format COG: GDAL's COG layout (IMAGE_STRUCTURE LAYOUT=COG, set only when the file was
// laid out as a COG), with the same values, descriptions and nodata as the plain GeoTIFF.
TEST(Bake, CogFormatWritesACloudOptimizedGeoTiff) {
  const fs::path plain = scratch() / "plain.tif", cog = scratch() / "cog.tif";
  const std::string args = "horizon --dem demo:300 --directions 4 --out ";
  BakeRun r = bake(args + plain.string());
  ASSERT_EQ(r.status, 0) << r.err;
  r = bake(args + cog.string() + " --format COG --co BLOCKSIZE=128");
  ASSERT_EQ(r.status, 0) << r.err;
  auto a = open(plain), b = open(cog);
  ASSERT_TRUE(a && b);
  EXPECT_EQ(imageStructure(a.get(), "LAYOUT"), "");
  EXPECT_EQ(imageStructure(b.get(), "LAYOUT"), "COG");
  EXPECT_EQ(imageStructure(b.get(), "COMPRESSION"), "ZSTD");
  int bx = 0, by = 0;
  b->GetRasterBand(1)->GetBlockSize(&bx, &by);
  EXPECT_EQ(bx, 128);
  EXPECT_GE(b->GetRasterBand(1)->GetOverviewCount(), 1);  // 300 > 128: overviews for tiles
  ASSERT_EQ(b->GetRasterCount(), 4);
  EXPECT_STREQ(b->GetRasterBand(2)->GetDescription(), "azimuth=90");
  EXPECT_EQ(b->GetRasterBand(1)->GetNoDataValue(), -9999.0);
  for (int k = 1; k <= 4; ++k) EXPECT_EQ(band(a.get(), k), band(b.get(), k)) << k;
}

// A COG keeps its input's georeferencing as the plain GeoTIFF does: a UTM DEM in, the COG's
// geotransform and CRS equal the input's, south-up input included (written back as it lay).
TEST(Bake, CogOutputKeepsTheInputsGeotransformAndCrs) {
  for (const RasterOrder order : {RasterOrder::kNorthUp, RasterOrder::kSouthUp}) {
    const fs::path dem = scratch() / "cog_in.tif", cog = scratch() / "cog_out.tif";
    std::vector<float> h(200 * 150);
    for (int r = 0; r < 150; ++r)
      for (int c = 0; c < 200; ++c) h[std::size_t(r) * 200 + c] = static_cast<float>(400 + 60 * std::sin(c * 0.07) * std::cos(r * 0.05));
    writeRaster(dem, 200, 150, h, {376000, 30, 0, 3808000, 0, -30}, 32611, order);
    const BakeRun r = bake("svf --dem " + dem.string() + " --directions 8 --out " + cog.string() + " --format COG");
    ASSERT_EQ(r.status, 0) << r.err;
    auto in = open(dem), out = open(cog);
    ASSERT_TRUE(in && out);
    EXPECT_EQ(imageStructure(out.get(), "LAYOUT"), "COG");
    double gi[6], go[6];
    ASSERT_EQ(in->GetGeoTransform(gi), CE_None);
    ASSERT_EQ(out->GetGeoTransform(go), CE_None) << "the COG has no geotransform";
    for (int i = 0; i < 6; ++i) EXPECT_DOUBLE_EQ(go[i], gi[i]) << "geotransform term " << i;
    ASSERT_NE(out->GetSpatialRef(), nullptr) << "the COG has no CRS";
    EXPECT_TRUE(out->GetSpatialRef()->IsSame(in->GetSpatialRef()));
    EXPECT_STREQ(out->GetSpatialRef()->GetAuthorityCode(nullptr), "32611");
  }
}

// The bake streams band-interleaved GeoTIFF writes through a small block cache; a
// pixel-interleaved tile holds every band, and evicted before the last band it is read back
// and written again. The same 16 bands of 512 x 512 texels (16 MB, twice the streaming
// cache) interleaved by pixel: the same values, and a file no larger than by band.
TEST(Bake, PixelInterleavedOutputIsWrittenOnce) {
  const fs::path byBand = scratch() / "band.tif", byPixel = scratch() / "pixel.tif";
  const std::string args = "horizon --dem demo:512 --directions 16 --out ";
  BakeRun r = bake(args + byBand.string());
  ASSERT_EQ(r.status, 0) << r.err;
  r = bake(args + byPixel.string() + " --co INTERLEAVE=PIXEL");
  ASSERT_EQ(r.status, 0) << r.err;
  auto a = open(byBand), b = open(byPixel);
  ASSERT_TRUE(a && b);
  EXPECT_EQ(imageStructure(b.get(), "INTERLEAVE"), "PIXEL");
  for (int k : {1, 16}) EXPECT_EQ(band(a.get(), k), band(b.get(), k)) << k;
  EXPECT_LE(fs::file_size(byPixel), fs::file_size(byBand) * 5 / 4);
}

}  // namespace
