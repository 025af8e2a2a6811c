// Colour from a user's image: each tile sample takes the image's colour at its position.
#include <gdal_priv.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "colour_image.h"

namespace terralux::render {
namespace {

// A terrain of 101 x 101 samples of 30 m at (1000, 5000) and an RGB image over the same
// ground at 15 m: red west of x = 2500 (terrain column 49.5 between sample centres), blue east.
TEST(ColourImage, SamplesTheImageAtEachTileSample) {
  GDALAllRegister();
  const std::string path =
      (std::filesystem::temp_directory_path() / ("terralux-colour-" + std::to_string(getpid()) + ".tif")).string();
  {
    GDALDriver* drv = GetGDALDriverManager()->GetDriverByName("GTiff");
    std::unique_ptr<GDALDataset> ds(drv->Create(path.c_str(), 202, 202, 3, GDT_Byte, nullptr));
    double gt[6] = {1000, 15, 0, 5000, 0, -15};
    ds->SetGeoTransform(gt);
    std::vector<std::uint8_t> band(202 * 202);
    for (int b = 1; b <= 3; ++b) {
      for (int r = 0; r < 202; ++r)
        for (int c = 0; c < 202; ++c) band[r * 202 + c] = (c < 100) == (b == 1) ? 255 : 0;
      if (b == 2) std::fill(band.begin(), band.end(), 0);
      ASSERT_EQ(ds->GetRasterBand(b)->RasterIO(GF_Write, 0, 0, 202, 202, band.data(), 202, 202,
                                               GDT_Byte, 0, 0), CE_None);
    }
  }
  v1::TerrainInfo info;
  info.set_width(101);
  info.set_height(101);
  info.set_tile_size(64);
  for (double g : {1000.0, 30.0, 0.0, 5000.0, 0.0, -30.0}) info.add_geotransform(g);
  const ColourImage image(path, info);
  TileData t;
  t.key = {0, 0, 0};
  t.width = t.height = 65;
  const auto rgb = image.colourFor(t);
  auto px = [&](int c, int r, int ch) { return rgb[(static_cast<std::size_t>(r) * 65 + c) * 3 + ch]; };
  EXPECT_EQ(px(10, 20, 0), 255);
  EXPECT_EQ(px(10, 20, 2), 0);
  EXPECT_EQ(px(48, 5, 0), 255);
  EXPECT_EQ(px(51, 5, 2), 255);
  EXPECT_EQ(px(51, 5, 0), 0);
  EXPECT_EQ(px(30, 30, 1), 0);
  // Level 1: sample c is level-0 sample 2c; tile (0, 0) covers columns 0..128 of level 0.
  t.key = {1, 0, 0};
  t.width = t.height = 51;
  const auto coarse = image.colourFor(t);
  EXPECT_EQ(coarse[(10 * 51 + 20) * 3], 255);      // level-0 column 40: red
  EXPECT_EQ(coarse[(10 * 51 + 30) * 3 + 2], 255);  // column 60: blue
  EXPECT_EQ(coarse[(10 * 51 + 50) * 3], 0);        // column 100 is the edge: blue
  // Outside the image: mid grey. Tile (1, 0) of level 0 spans columns 64 to 128; the image
  // ends at x = 4030, column 101.
  t.key = {0, 1, 0};
  t.width = t.height = 65;
  const auto east = image.colourFor(t);
  for (int ch = 0; ch < 3; ++ch) {
    EXPECT_EQ(east[(10 * 65 + 60) * 3 + ch], 128) << ch;  // column 124
    EXPECT_EQ(east[(10 * 65 + 20) * 3 + ch], ch == 2 ? 255 : 0) << ch;  // column 84: blue
  }
  std::filesystem::remove(path);
  EXPECT_THROW(ColourImage("/nonexistent.tif", info), std::runtime_error);
}

}  // namespace
}  // namespace terralux::render
