#include "geo/raster_source.h"

#include <GeographicLib/Geodesic.hpp>
#include <cpl_conv.h>
#include <gdal_priv.h>
#include <ogr_spatialref.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <tuple>
#include <vector>

#include "geo/gdal_util.h"

namespace terralux::geo {

namespace {

std::string describeGeotransform(const std::array<double, 6>& g) {
  char text[160];
  std::snprintf(text, sizeof text, "geotransform %g, %g, %g, %g, %g, %g", g[0], g[1], g[2], g[3],
                g[4], g[5]);
  return text;
}

}  // namespace

RasterSource::RasterSource(const std::string& path) : path_(path) {
  detail::registerGdal();
  dataset_ = static_cast<GDALDataset*>(GDALOpen(path.c_str(), GA_ReadOnly));
  if (!dataset_)
    throw RasterError(path + ": cannot open as a raster: " + detail::lastGdalError());
  // From here on the destructor does not run on a throw, so close by hand.
  auto fail = [&](const std::string& why) {
    GDALClose(dataset_);
    dataset_ = nullptr;
    throw RasterError(path + ": " + why);
  };
  if (dataset_->GetRasterCount() < 1) fail("has no raster band");
  width_ = dataset_->GetRasterXSize();
  height_ = dataset_->GetRasterYSize();
  // A header can claim any size, and a whole read or the coarse levels of a windowed terrain
  // would size their buffers from it (std::bad_alloc at 2^31 - 1 a side).
  if (width_ < 1 || height_ < 1 || width_ > kMaxSide || height_ > kMaxSide ||
      std::int64_t{width_} * height_ > kMaxCells)
    fail("its size, " + std::to_string(width_) + " x " + std::to_string(height_) +
         " cells, is outside what terralux reads (1 to 2^30 a side, 2^40 cells in all)");
  double gt[6];
  if (dataset_->GetGeoTransform(gt) == CE_None)
    std::copy(gt, gt + 6, georef_.geotransform.begin());
  auto& g = georef_.geotransform;
  for (double v : g)
    if (!std::isfinite(v)) fail("the geotransform is not finite (" + describeGeotransform(g) + ")");
  if (g[2] != 0 || g[4] != 0) fail("rotated or sheared geotransforms are not supported");
  if (g[1] == 0 || g[5] == 0) fail("the geotransform has a zero cell size");
  // Held north up and west to east whatever the file's order: a south-up file (g[5] > 0)
  // read as it lies would be mirrored, its eastern horizons labelled west.
  georef_.rows_flipped = g[5] > 0;
  georef_.columns_flipped = g[1] < 0;
  if (georef_.columns_flipped) {
    g[0] += g[1] * width_;
    g[1] = -g[1];
  }
  if (georef_.rows_flipped) {
    g[3] += g[5] * height_;
    g[5] = -g[5];
  }
  if (const OGRSpatialReference* srs = dataset_->GetSpatialRef()) {
    char* wkt = nullptr;
    if (srs->exportToWkt(&wkt) == OGRERR_NONE && wkt) georef_.wkt = wkt;
    CPLFree(wkt);
    georef_.geographic = srs->IsGeographic();
  }
  // No CRS, but cells of under a centimetre inside longitude and latitude bounds: degrees
  // (an SRTM grid without its .prj, say), which read as metres would make every slope near
  // vertical. Read it as WGS 84 and say so.
  const double lonEnd = g[0] + g[1] * width_, latEnd = g[3] + g[5] * height_;
  if (georef_.wkt.empty() && std::fabs(g[1]) < 0.01 && std::fabs(g[5]) < 0.01 &&
      std::max(std::fabs(g[0]), std::fabs(lonEnd)) <= 180 &&
      std::max(std::fabs(g[3]), std::fabs(latEnd)) <= 90) {
    OGRSpatialReference wgs84;
    wgs84.SetWellKnownGeogCS("WGS84");
    char* wkt = nullptr;
    if (wgs84.exportToWkt(&wkt) == OGRERR_NONE && wkt) georef_.wkt = wkt;
    CPLFree(wkt);
    georef_.geographic = true;
    std::fprintf(stderr, "terralux: %s has no CRS and cells of %g x %g: read as WGS 84 degrees\n",
                 path.c_str(), std::fabs(g[1]), std::fabs(g[5]));
  }
  if (georef_.geographic) {
    // Degrees must lie on the globe: edges within half a cell past the poles (a grid of
    // cell-centred samples reaches that far), a span of at most 360 degrees and a cell.
    const double north = g[3], south = g[3] + g[5] * height_;
    const double slack = std::fabs(g[5]) / 2 + 1e-9;
    if (north > 90 + slack || south < -90 - slack)
      fail("its latitudes run from " + std::to_string(south) + " to " + std::to_string(north) +
           " degrees, past the poles (" + describeGeotransform(g) + ")");
    if (g[1] * width_ > 360 + g[1] * (1 + 1e-6))
      fail("its longitudes span " + std::to_string(g[1] * width_) +
           " degrees, more than the globe (" + describeGeotransform(g) + ")");
    // A global grid whose last column repeats the first (-180 and +180, 360 degrees and a
    // cell wide): held without the repeat, so that it closes east-west like a 360-degree one.
    if (!georef_.columns_flipped && std::fabs(g[1] * (width_ - 1) - 360.0) <= 1e-6 * g[1]) {
      georef_.repeated_column = true;
      --width_;
    }
  }
  GDALRasterBand* band = dataset_->GetRasterBand(1);
  // Found by fuzz_raster: a header can claim blocks (strips, tiles) of any size, and GDAL
  // allocates a whole block to read any part of it.
  int blockW = 0, blockH = 0;
  band->GetBlockSize(&blockW, &blockH);
  const double blockBytes = static_cast<double>(blockW) * blockH *
                            std::max(1, GDALGetDataTypeSizeBytes(band->GetRasterDataType()));
  if (blockW < 1 || blockH < 1 || blockBytes > 256.0 * (1 << 20))
    fail("its blocks (" + std::to_string(blockW) + " x " + std::to_string(blockH) +
         ") are larger than 256 MiB; rewrite it tiled (gdal_translate -co TILED=YES)");
  int has = 0;
  nodata_ = band->GetNoDataValue(&has);
  hasNodata_ = has != 0;
  int hasScale = 0, hasOffset = 0;
  const double scale = band->GetScale(&hasScale), offset = band->GetOffset(&hasOffset);
  if (hasScale) scale_ = scale;
  if (hasOffset) offset_ = offset;
  std::tie(dx_, dy_) = cellSizeAtRow(height_ / 2.0);
  // Found by fuzz_raster: a geotransform can claim any cell size.
  if (!(std::isfinite(dx_) && dx_ > 0 && std::isfinite(dy_) && dy_ > 0 && dx_ < 1e7 && dy_ < 1e7))
    fail("the cell size (" + std::to_string(dx_) + " x " + std::to_string(dy_) +
         " m) is not a positive, finite length");
}

RasterSource::~RasterSource() {
  if (dataset_) GDALClose(dataset_);
}

std::pair<double, double> RasterSource::cellSizeAtRow(double row) const {
  const auto& g = georef_.geotransform;
  double dx = std::fabs(g[1]), dy = std::fabs(g[5]);
  if (georef_.geographic) {
    // The WGS 84 geodesic lengths of one cell east-west and north-south at this row.
    const double lat = std::clamp(g[3] + g[5] * row, -89.999, 89.999);
    const double lon = g[0] + g[1] * width_ / 2.0;
    const auto& geod = GeographicLib::Geodesic::WGS84();
    geod.Inverse(lat, lon, lat, lon + dx, dx);
    // A row against a pole: lat -/+ dy / 2 may round past 90, where GeographicLib gives NaN.
    geod.Inverse(std::max(-90.0, lat - dy / 2), lon, std::min(90.0, lat + dy / 2), lon, dy);
  }
  return {dx, dy};
}

Heightfield RasterSource::read(int x0, int y0, int w, int h, bool atWindowLatitude) const {
  if (x0 < 0 || y0 < 0 || w <= 0 || h <= 0 || x0 + w > width_ || y0 + h > height_)
    throw RasterError(path_ + ": window outside the raster");
  std::vector<float> heights(static_cast<std::size_t>(w) * h);
  {
    std::lock_guard lock(mutex_);
    GDALRasterBand* band = dataset_->GetRasterBand(1);
    const int fx0 = georef_.columns_flipped ? width_ - x0 - w : x0;
    const int fy0 = georef_.rows_flipped ? height_ - y0 - h : y0;
    if (band->RasterIO(GF_Read, fx0, fy0, w, h, heights.data(), w, h, GDT_Float32, 0, 0) !=
        CE_None)
      throw RasterError(path_ + ": cannot read band 1: " + detail::lastGdalError());
  }
  toNorthUp(heights, w, h);
  toHeights(heights);
  auto [dx, dy] = atWindowLatitude ? cellSizeAtRow(y0 + h / 2.0) : std::pair{dx_, dy_};
  if (!(std::isfinite(dx) && dx > 0 && std::isfinite(dy) && dy > 0)) std::tie(dx, dy) = std::pair{dx_, dy_};
  return Heightfield(w, h, dx, dy, std::move(heights));
}

void RasterSource::toNorthUp(std::vector<float>& values, int w, int h) const {
  if (georef_.rows_flipped)
    for (int r = 0; r < h / 2; ++r)
      std::swap_ranges(values.begin() + static_cast<std::ptrdiff_t>(r) * w,
                       values.begin() + static_cast<std::ptrdiff_t>(r + 1) * w,
                       values.begin() + static_cast<std::ptrdiff_t>(h - 1 - r) * w);
  if (georef_.columns_flipped)
    for (int r = 0; r < h; ++r)
      std::reverse(values.begin() + static_cast<std::ptrdiff_t>(r) * w,
                   values.begin() + static_cast<std::ptrdiff_t>(r + 1) * w);
}

void RasterSource::toHeights(std::vector<float>& values) const {
  const float nd = static_cast<float>(nodata_);
  const bool scaled = scale_ != 1 || offset_ != 0;
  for (float& v : values) {
    if (hasNodata_ && (v == nd || (std::isnan(nodata_) && std::isnan(v)))) v = NAN;
    else if (scaled) v = static_cast<float>(v * scale_ + offset_);
  }
}

Heightfield RasterSource::readSampled(int factor, bool* fromOverview) const {
  if (factor < 1) throw RasterError(path_ + ": sampling factor below 1");
  return readSampled(factor, 0, 0, (width_ + factor - 1) / factor,
                     (height_ + factor - 1) / factor, fromOverview);
}

Heightfield RasterSource::readSampled(int factor, int x0, int y0, int w, int h,
                                      bool* fromOverview) const {
  if (factor < 1) throw RasterError(path_ + ": sampling factor below 1");
  const int sw = (width_ + factor - 1) / factor, sh = (height_ + factor - 1) / factor;
  if (x0 < 0 || y0 < 0 || w <= 0 || h <= 0 || x0 + w > sw || y0 + h > sh)
    throw RasterError(path_ + ": sampled window outside the raster");
  std::vector<float> heights(static_cast<std::size_t>(w) * h);
  bool overview = false;
  {
    std::lock_guard lock(mutex_);
    GDALRasterBand* band = dataset_->GetRasterBand(1);
    // An overview is of the file's own grid: it is used only where its cells fall on the
    // north-up samples, that is unless a flipped side is not a whole number of cells.
    const int fileWidth = width_ + (georef_.repeated_column ? 1 : 0);
    const int overviewWidth = (fileWidth + factor - 1) / factor;
    const bool aligned = (!georef_.rows_flipped || height_ % factor == 0) &&
                         (!georef_.columns_flipped || width_ % factor == 0);
    for (int i = 0; aligned && i < band->GetOverviewCount() && !overview; ++i) {
      GDALRasterBand* o = band->GetOverview(i);
      if (!o || o->GetXSize() != overviewWidth || o->GetYSize() != sh) continue;
      const int ox0 = georef_.columns_flipped ? sw - x0 - w : x0;
      const int oy0 = georef_.rows_flipped ? sh - y0 - h : y0;
      if (o->RasterIO(GF_Read, ox0, oy0, w, h, heights.data(), w, h, GDT_Float32, 0, 0) !=
          CE_None)
        throw RasterError(path_ + ": cannot read an overview: " + detail::lastGdalError());
      overview = true;
    }
    // No overview of that size: GDAL's nearest neighbour over the window in one call (far
    // faster than a call per row through a VRT's sources), the window moved by half a
    // level cell so that it picks base sample (j factor, i factor) rather than the one
    // around (j + 1/2) factor. Exact for GeoTIFFs and one-level VRTs; a nested VRT rounds
    // its inner windows and may take another sample of the same neighbourhood.
    if (!overview) {
      // The base samples the window's picks lie in (the last may be past a partial cell),
      // in the file's own order: north-up sample (j, i) is base (j factor, i factor) from
      // the north-west, which a flipped file holds counted from its other side.
      int bx0 = x0 * factor, by0 = y0 * factor;
      const int bw = std::min(width_ - bx0, (w - 1) * factor + 1);
      const int bh = std::min(height_ - by0, (h - 1) * factor + 1);
      if (georef_.columns_flipped) bx0 = width_ - bx0 - bw;
      if (georef_.rows_flipped) by0 = height_ - by0 - bh;
      GDALRasterIOExtraArg window;
      INIT_RASTERIO_EXTRA_ARG(window);
      window.eResampleAlg = GRIORA_NearestNeighbour;
      window.bFloatingPointWindowValidity = TRUE;
      window.dfXOff = bx0 + 0.5 - 0.5 * factor;
      window.dfYOff = by0 + 0.5 - 0.5 * factor;
      window.dfXSize = static_cast<double>(w) * factor;
      window.dfYSize = static_cast<double>(h) * factor;
      if (band->RasterIO(GF_Read, bx0, by0, bw, bh, heights.data(), w, h, GDT_Float32, 0, 0,
                         &window) != CE_None)
        throw RasterError(path_ + ": cannot read band 1: " + detail::lastGdalError());
    }
  }
  if (fromOverview) *fromOverview = overview;
  toNorthUp(heights, w, h);
  toHeights(heights);
  return Heightfield(w, h, dx_ * factor, dy_ * factor, std::move(heights));
}

}  // namespace terralux::geo
