// terralux-bake --fill-voids: every product computed over the DEM filled as gdal_fillnodata.py
// fills it (same distance and smoothing) equals that product baked from GDAL's own filled
// file, with the voids written as nodata (--void-mask nodata, the default) or as ground with a
// mask band marking exactly the DEM's voids (--void-mask band). The oracle is GDAL's tool's
// output file, not the bake's fill.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <tuple>
#include <vector>

#include "engine/terrain_generator.h"
#include "test_rasters.h"
#include "tools/bake_run.h"

namespace terralux::test {
namespace bake_void_fill_test {

namespace fs = std::filesystem;
constexpr int kSide = 128;

std::vector<float> holed() {
  TerrainSpec spec;
  spec.width = spec.height = kSide;
  spec.seed = 41;
  const Heightfield f = generateTerrain(spec);
  std::vector<float> h(f.heights().begin(), f.heights().end());
  for (int r = 30; r < 42; ++r)
    for (int c = 50; c < 66; ++c) h[std::size_t(r) * kSide + c] = NAN;
  for (int i = 0; i < 12; ++i) h[std::size_t(i * 7 + 3) * kSide + i * 5 + 2] = NAN;
  // 48 x 48: its centre is beyond the search distance of 20 and stays a void.
  for (int r = 72; r < 120; ++r)
    for (int c = 72; c < 120; ++c) h[std::size_t(r) * kSide + c] = NAN;
  return h;
}

struct Dems {
  fs::path holed, filled;  // the DEM, and gdal_fillnodata.py -md 20 -si 1 of it
};

const Dems& dems() {
  static const Dems d = [] {
    Dems out{scratch() / "holed.tif", scratch() / "gdal-filled.tif"};
    writeRaster(out.holed, kSide, kSide, holed(), {0, 30, 0, 0, 0, -30}, 0);
    fs::remove(out.filled);
    const std::string cmd = "gdal_fillnodata.py -q -md 20 -si 1 " + out.holed.string() + " " +
                            out.filled.string();
    EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
    return out;
  }();
  return d;
}

// Band b of the product `args` bakes from `input` into `name`.tif.
std::vector<float> baked(const std::string& product, const fs::path& input,
                         const std::string& args, const std::string& name, int b = 1) {
  const fs::path out = scratch() / (name + ".tif");
  const BakeRun run = bake(product + " --dem " + input.string() + " " + args + " --out " +
                           out.string());
  EXPECT_EQ(run.status, 0) << run.err;
  auto ds = open(out);
  return ds ? band(ds.get(), b) : std::vector<float>{};
}

TEST(BakeVoidFill, EveryProductIsThatOfTheGdalFilledDemWithVoidsAsNodata) {
  const std::vector<float> base = holed();
  const std::string fill = "--fill-voids --fill-distance 20 --fill-smoothing 1";
  const char* sun = "--sun 250,20";
  for (const auto& [product, args, b] :
       {std::tuple{"horizon", "--directions 8", 3}, std::tuple{"svf", "", 1},
        std::tuple{"shadow", sun, 1}, std::tuple{"lightmap", sun, 2}}) {
    SCOPED_TRACE(product);
    const auto ours = baked(product, dems().holed, std::string(args) + " " + fill, "ours", b);
    const auto gdal = baked(product, dems().filled, args, "gdal", b);
    const auto plain = baked(product, dems().holed, args, "plain", b);
    ASSERT_EQ(ours.size(), base.size());
    ASSERT_EQ(gdal.size(), base.size());
    int voids = 0, differ = 0, plainDiffers = 0;
    for (std::size_t i = 0; i < base.size(); ++i) {
      if (std::isnan(base[i])) {
        ++voids;
        EXPECT_EQ(ours[i], -9999.0f) << "a void is nodata, sample " << i;
        continue;
      }
      differ += std::abs(ours[i] - gdal[i]) > 1e-4f * std::max(1.0f, std::abs(gdal[i]));
      plainDiffers += std::abs(plain[i] - gdal[i]) > 1e-4f * std::max(1.0f, std::abs(gdal[i]));
    }
    EXPECT_GT(voids, 150);
    EXPECT_EQ(differ, 0);
    // The fill reaches the product: without it the ground around the voids differs.
    EXPECT_GT(plainDiffers, 0);
  }
}

TEST(BakeVoidFill, AMaskBandMarksExactlyTheVoidsOfGroundLitAsFilled) {
  const std::vector<float> base = holed();
  const fs::path out = scratch() / "masked.tif";
  const BakeRun run = bake("svf --dem " + dems().holed.string() +
                           " --fill-voids --fill-distance 20 --fill-smoothing 1 --void-mask band"
                           " --out " + out.string());
  ASSERT_EQ(run.status, 0) << run.err;
  const auto gdal = baked("svf", dems().filled, "", "gdal-svf");
  auto ds = open(out);
  ASSERT_TRUE(ds);
  GDALRasterBand* svf = ds->GetRasterBand(1);
  ASSERT_EQ(svf->GetMaskFlags(), GMF_PER_DATASET);
  std::vector<std::uint8_t> mask(base.size());
  ASSERT_EQ(svf->GetMaskBand()->RasterIO(GF_Read, 0, 0, kSide, kSide, mask.data(), kSide, kSide,
                                         GDT_Byte, 0, 0),
            CE_None);
  const std::vector<float> values = band(ds.get(), 1);
  for (std::size_t i = 0; i < base.size(); ++i) {
    EXPECT_EQ(mask[i] == 0, std::isnan(base[i])) << i;
    // The voids too: lit as the filled ground, or nodata beyond the search distance.
    EXPECT_NEAR(values[i], gdal[i], 1e-4) << i;
  }
}

TEST(BakeVoidFill, FillOptionsWithoutFillVoidsAndAMaskBandOutsideGeoTiffAreRefused) {
  for (const char* out : {"masked.png", "masked.exr"}) {
    const BakeRun run = bake(std::string("lightmap --dem demo:32 --sun 135,30 --fill-voids "
                                         "--void-mask band --out ") + (scratch() / out).string());
    EXPECT_EQ(run.status, 1) << out;
    EXPECT_NE(run.err.find("cannot hold a mask band"), std::string::npos) << run.err;
  }
  for (const char* extra : {"--fill-distance 10", "--fill-smoothing 2", "--void-mask band"}) {
    const BakeRun run = bake(std::string("svf --dem demo:32 ") + extra + " --out " +
                             (scratch() / "refused.tif").string());
    EXPECT_EQ(run.status, 1) << extra;
    EXPECT_NE(run.err.find("needs --fill-voids"), std::string::npos) << run.err;
  }
}

}  // namespace bake_void_fill_test
}  // namespace terralux::test
