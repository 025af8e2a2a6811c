// GeoTIFF DEMs written for the tests with GDAL, in any of the orders a file may hold its
// rows and columns: north up (the usual), south up (a positive y pixel size, as some numpy
// tools write) or east to west, the same ground either way.
#pragma once

#include <gdal_priv.h>
#include <ogr_spatialref.h>

#include <algorithm>
#include <array>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <vector>

namespace terralux::test {

enum class RasterOrder { kNorthUp, kSouthUp, kEastToWest };

// Writes `heights` (width x height, row 0 the north, column 0 the west; NaN = nodata -9999)
// over `northUpGt` (GDAL's geotransform of the north-up file) in `order`, with the CRS of
// `epsg` (0: none).
inline void writeRaster(const std::filesystem::path& path, int width, int height,
                        const std::vector<float>& heights, std::array<double, 6> northUpGt,
                        int epsg, RasterOrder order = RasterOrder::kNorthUp) {
  GDALAllRegister();
  GDALDriver* drv = GetGDALDriverManager()->GetDriverByName("GTiff");
  struct RasterCloser {
    void operator()(GDALDataset* d) const { GDALClose(d); }
  };
  std::unique_ptr<GDALDataset, RasterCloser> ds(
      drv->Create(path.c_str(), width, height, 1, GDT_Float32, nullptr));
  if (!ds) throw std::runtime_error("cannot create " + path.string());
  std::array<double, 6> g = northUpGt;
  std::vector<float> v(heights.size());
  for (int r = 0; r < height; ++r)
    for (int c = 0; c < width; ++c) {
      const int fr = order == RasterOrder::kSouthUp ? height - 1 - r : r;
      const int fc = order == RasterOrder::kEastToWest ? width - 1 - c : c;
      const float x = heights[static_cast<std::size_t>(r) * width + c];
      v[static_cast<std::size_t>(fr) * width + fc] = std::isnan(x) ? -9999.0f : x;
    }
  if (order == RasterOrder::kSouthUp) {
    g[3] += g[5] * height;
    g[5] = -g[5];
  } else if (order == RasterOrder::kEastToWest) {
    g[0] += g[1] * width;
    g[1] = -g[1];
  }
  ds->SetGeoTransform(g.data());
  if (epsg) {
    OGRSpatialReference srs;
    srs.importFromEPSG(epsg);
    ds->SetSpatialRef(&srs);
  }
  ds->GetRasterBand(1)->SetNoDataValue(-9999);
  if (ds->GetRasterBand(1)->RasterIO(GF_Write, 0, 0, width, height, v.data(), width, height,
                                     GDT_Float32, 0, 0) != CE_None)
    throw std::runtime_error("cannot write " + path.string());
}

// `v` (width x height, row-major) with its rows in reverse order, or its columns.
inline std::vector<float> rowsReversed(const std::vector<float>& v, int width, int height) {
  std::vector<float> out(v.size());
  for (int r = 0; r < height; ++r)
    std::copy_n(v.begin() + static_cast<std::ptrdiff_t>(r) * width, width,
                out.begin() + static_cast<std::ptrdiff_t>(height - 1 - r) * width);
  return out;
}
inline std::vector<float> columnsReversed(const std::vector<float>& v, int width, int height) {
  std::vector<float> out(v);
  for (int r = 0; r < height; ++r)
    std::reverse(out.begin() + static_cast<std::ptrdiff_t>(r) * width,
                 out.begin() + static_cast<std::ptrdiff_t>(r + 1) * width);
  return out;
}

}  // namespace terralux::test
