// An open GDAL raster read by windows: a tile and the terrain around it are read on demand,
// never the whole raster, so terrains larger than memory can be served.
#pragma once

#include <cstdint>
#include <memory>
#include <mutex>
#include <string>

#include "engine/heightfield.h"
#include "geo/raster_io.h"

class GDALDataset;

namespace terralux::geo {

class RasterSource {
 public:
  // The largest raster opened: 2^30 samples a side (window arithmetic stays inside int) and
  // 2^40 in all (4 TiB of Float32 heights, a 2^20 square; the 40000 x 40000 bench terrain is
  // 1.6e9). A header may claim up to 2^31 - 1 a side; larger claims are refused at open, before
  // any buffer is sized from them.
  static constexpr int kMaxSide = 1 << 30;
  static constexpr std::int64_t kMaxCells = std::int64_t{1} << 40;

  // Opens band 1 of any GDAL raster; throws RasterError naming the file and the problem (a
  // size past kMaxSide or kMaxCells among them). A south-up or east-to-west file is read north
  // up and west to east (georef() says how the file lies); windows and samples are of that.
  explicit RasterSource(const std::string& path);
  ~RasterSource();
  RasterSource(const RasterSource&) = delete;
  RasterSource& operator=(const RasterSource&) = delete;

  const std::string& path() const { return path_; }
  int width() const { return width_; }
  int height() const { return height_; }
  const Georeference& georef() const { return georef_; }
  // Metric cell size (metres) over the whole raster: from the geotransform for projected
  // and local rasters; for geographic ones, the WGS 84 geodesic length at the central row.
  double dx() const { return dx_; }
  double dy() const { return dy_; }
  // Metric cell size at a row of a geographic raster (east-west cells shrink with cos(lat));
  // dx()/dy() for other rasters.
  std::pair<double, double> cellSizeAtRow(double row) const;

  // Samples [x0, x0 + w) x [y0, y0 + h), which must lie inside the raster. Declared nodata
  // and NaN become voids (filled for occlusion); a band scale and offset are applied. The cell
  // size is the raster's (cellSizeAtRow of the window's centre when atWindowLatitude).
  // Thread-safe: reads are serialised (a GDAL dataset is not safe for concurrent use).
  Heightfield read(int x0, int y0, int w, int h, bool atWindowLatitude = false) const;

  // One sample in `factor` (a power of two) of each row and column, ceil(width / factor) x
  // ceil(height / factor) in all, at the raster's cell size times factor, voids as in
  // read(): the raster's overview of exactly that size where it has one (GDAL's resampling,
  // sample j around base (j + 1/2) factor), else base samples (j factor, i factor) by GDAL's
  // nearest neighbour (another sample near it in a nested VRT), which reads only the blocks
  // holding them. `fromOverview`, when given, says which.
  Heightfield readSampled(int factor, bool* fromOverview = nullptr) const;
  // Samples [x0, x0 + w) x [y0, y0 + h) of that sampled raster (which they must lie in): a
  // window of the same samples as the whole, reading only the blocks under it.
  Heightfield readSampled(int factor, int x0, int y0, int w, int h,
                          bool* fromOverview = nullptr) const;

 private:
  std::string path_;
  GDALDataset* dataset_ = nullptr;
  int width_ = 0, height_ = 0;
  Georeference georef_;
  double dx_ = 1, dy_ = 1;
  bool hasNodata_ = false;
  double nodata_ = 0, scale_ = 1, offset_ = 0;
  void toHeights(std::vector<float>& values) const;  // nodata to NaN, scale and offset
  // A w x h window read in the file's order, turned north up and west to east.
  void toNorthUp(std::vector<float>& values, int w, int h) const;
  mutable std::mutex mutex_;
};

}  // namespace terralux::geo
