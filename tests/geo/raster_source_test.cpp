// RasterSource at open: a header's claimed size is checked before anything is sized from it.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "geo/raster_io.h"
#include "geo/raster_source.h"
#include "scratch_dir.h"

namespace terralux::geo {
namespace {

namespace fs = std::filesystem;

// A VRT of width x height Float32 cells with no sources (zeros): opening it reads nothing.
std::string emptyVrt(long long width, long long height) {
  std::ostringstream name;
  name << width << "x" << height << ".vrt";
  const fs::path p = terralux::test::scratchDir("terralux-geo-test-") / name.str();
  std::ofstream(p) << "<VRTDataset rasterXSize=\"" << width << "\" rasterYSize=\"" << height
                   << "\">\n  <GeoTransform>0, 30, 0, 0, 0, -30</GeoTransform>\n"
                   << "  <VRTRasterBand dataType=\"Float32\" band=\"1\"/>\n</VRTDataset>\n";
  return p.string();
}

// The message RasterSource's constructor throws for `path`, or "" when it opens.
std::string openError(const std::string& path) {
  try {
    const RasterSource source(path);
    return "";
  } catch (const RasterError& e) {
    return e.what();
  }
}

// The largest header GDAL takes, 2^31 - 1 a side: the server used to die of std::bad_alloc
// building its coarse levels, a whole read of std::length_error. Refused at open, naming the
// file and the size.
TEST(RasterSource, RefusesAnAbsurdSizeAtOpen) {
  const std::string path = emptyVrt(2147483647, 2147483647);
  const std::string why = openError(path);
  EXPECT_NE(why.find(path), std::string::npos) << why;
  EXPECT_NE(why.find("2147483647 x 2147483647 cells"), std::string::npos) << why;
  EXPECT_THROW(readTerrain(path), RasterError);
}

// The limits as documented: 2^40 cells (a 2^20 square opens, one row more does not) and 2^30
// a side (however few the cells).
TEST(RasterSource, SizeLimitsAreTheDocumentedOnes) {
  EXPECT_EQ(openError(emptyVrt(1 << 20, 1 << 20)), "");
  EXPECT_NE(openError(emptyVrt(1 << 20, (1 << 20) + 1)).find("1048576 x 1048577 cells"),
            std::string::npos);
  EXPECT_EQ(openError(emptyVrt(1 << 30, 16)), "");
  EXPECT_NE(openError(emptyVrt((1 << 30) + 1, 16)).find("1073741825 x 16 cells"),
            std::string::npos);
}

}  // namespace
}  // namespace terralux::geo
