#include "colour_image.h"

#include <gdal_priv.h>
#include <ogr_spatialref.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace terralux::render {

struct ColourImage::Impl {
  int width = 0, height = 0;      // of the decimated pixels
  std::vector<std::uint8_t> rgb;  // width * height * 3
  double inverse[6] = {0, 1, 0, 0, 0, 1};  // image CRS -> decimated pixel
  double terrainGt[6] = {0, 1, 0, 0, 0, -1};
  int tileSize = 256;
  std::unique_ptr<OGRCoordinateTransformation> toImage;  // null: same coordinates
};

ColourImage::ColourImage(const std::string& path, const v1::TerrainInfo& terrain, int maxSide)
    : impl_(std::make_unique<Impl>()) {
  GDALAllRegister();
  std::unique_ptr<GDALDataset> ds(static_cast<GDALDataset*>(GDALOpen(path.c_str(), GA_ReadOnly)));
  if (!ds) throw std::runtime_error(path + ": cannot open as a raster");
  const int bands = ds->GetRasterCount();
  if (bands < 1) throw std::runtime_error(path + ": has no band");
  const int w = ds->GetRasterXSize(), h = ds->GetRasterYSize();
  const double scale = std::min(1.0, static_cast<double>(maxSide) / std::max(w, h));
  impl_->width = std::max(1, static_cast<int>(w * scale));
  impl_->height = std::max(1, static_cast<int>(h * scale));
  const int n = impl_->width * impl_->height;
  impl_->rgb.resize(static_cast<std::size_t>(n) * 3);
  const int use = bands >= 3 ? 3 : 1;
  int bandMap[3] = {1, 2, 3};
  std::vector<std::uint8_t> planes(static_cast<std::size_t>(n) * use);
  GDALRasterIOExtraArg extra;
  INIT_RASTERIO_EXTRA_ARG(extra);
  extra.eResampleAlg = GRIORA_Average;
  // 8-bit images are read as they are; others are stretched from their band's range.
  if (ds->GetRasterBand(1)->GetRasterDataType() == GDT_Byte) {
    if (ds->RasterIO(GF_Read, 0, 0, w, h, planes.data(), impl_->width, impl_->height, GDT_Byte,
                     use, bandMap, 0, 0, 0, &extra) != CE_None)
      throw std::runtime_error(path + ": cannot read");
  } else {
    std::vector<double> v(planes.size());
    if (ds->RasterIO(GF_Read, 0, 0, w, h, v.data(), impl_->width, impl_->height, GDT_Float64,
                     use, bandMap, 0, 0, 0, &extra) != CE_None)
      throw std::runtime_error(path + ": cannot read");
    double lo = INFINITY, hi = -INFINITY;
    for (double x : v)
      if (std::isfinite(x)) lo = std::min(lo, x), hi = std::max(hi, x);
    for (std::size_t i = 0; i < v.size(); ++i)
      planes[i] = static_cast<std::uint8_t>(
          hi > lo && std::isfinite(v[i]) ? std::clamp((v[i] - lo) / (hi - lo) * 255, 0.0, 255.0) : 128);
  }
  for (int i = 0; i < n; ++i)
    for (int ch = 0; ch < 3; ++ch)
      impl_->rgb[static_cast<std::size_t>(i) * 3 + ch] =
          planes[static_cast<std::size_t>(use == 3 ? ch : 0) * n + i];
  double gt[6];
  if (ds->GetGeoTransform(gt) != CE_None)
    throw std::runtime_error(path + ": has no geotransform: it cannot be placed on the terrain");
  // Scale the geotransform to the decimated pixels, then invert it.
  gt[1] *= static_cast<double>(w) / impl_->width;
  gt[2] *= static_cast<double>(h) / impl_->height;
  gt[4] *= static_cast<double>(w) / impl_->width;
  gt[5] *= static_cast<double>(h) / impl_->height;
  if (!GDALInvGeoTransform(gt, impl_->inverse))
    throw std::runtime_error(path + ": its geotransform cannot be inverted");
  if (terrain.geotransform_size() == 6)
    for (int i = 0; i < 6; ++i) impl_->terrainGt[i] = terrain.geotransform(i);
  impl_->tileSize = terrain.tile_size();
  const OGRSpatialReference* imageSrs = ds->GetSpatialRef();
  if (imageSrs && !terrain.crs_wkt().empty()) {
    OGRSpatialReference terrainSrs;
    if (terrainSrs.importFromWkt(terrain.crs_wkt().c_str()) == OGRERR_NONE &&
        !terrainSrs.IsSame(imageSrs)) {
      OGRSpatialReference image(*imageSrs);
      terrainSrs.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
      image.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
      impl_->toImage.reset(OGRCreateCoordinateTransformation(&terrainSrs, &image));
      if (!impl_->toImage) throw std::runtime_error(path + ": no transform from the terrain's CRS");
    }
  }
}

ColourImage::~ColourImage() = default;

std::vector<std::uint8_t> ColourImage::colourFor(const TileData& t) const {
  const Impl& m = *impl_;
  const int f = 1 << t.key.level;
  std::vector<std::uint8_t> out(static_cast<std::size_t>(t.width) * t.height * 3, 128);
  std::vector<double> xs(static_cast<std::size_t>(t.width)), ys(xs.size());
  for (int r = 0; r < t.height; ++r) {
    for (int c = 0; c < t.width; ++c) {
      // Level-0 sample of this tile sample, then its centre in the terrain's coordinates.
      const double col = (t.key.x * m.tileSize + c) * f + 0.5, row = (t.key.y * m.tileSize + r) * f + 0.5;
      xs[c] = m.terrainGt[0] + col * m.terrainGt[1] + row * m.terrainGt[2];
      ys[c] = m.terrainGt[3] + col * m.terrainGt[4] + row * m.terrainGt[5];
    }
    if (m.toImage) m.toImage->Transform(t.width, xs.data(), ys.data());
    for (int c = 0; c < t.width; ++c) {
      // Pixel coordinates with pixel centres at integers, for bilinear filtering.
      const double px = m.inverse[0] + xs[c] * m.inverse[1] + ys[c] * m.inverse[2] - 0.5;
      const double py = m.inverse[3] + xs[c] * m.inverse[4] + ys[c] * m.inverse[5] - 0.5;
      if (!(px >= -0.5 && py >= -0.5 && px <= m.width - 0.5 && py <= m.height - 0.5)) continue;
      const double cx = std::clamp(px, 0.0, m.width - 1.0), cy = std::clamp(py, 0.0, m.height - 1.0);
      const int x0 = std::min(static_cast<int>(cx), std::max(0, m.width - 2));
      const int y0 = std::min(static_cast<int>(cy), std::max(0, m.height - 2));
      const int x1 = std::min(x0 + 1, m.width - 1), y1 = std::min(y0 + 1, m.height - 1);
      const double fx = cx - x0, fy = cy - y0;
      for (int ch = 0; ch < 3; ++ch) {
        auto at = [&](int x, int y) { return m.rgb[(static_cast<std::size_t>(y) * m.width + x) * 3 + ch]; };
        const double top = at(x0, y0) + fx * (at(x1, y0) - at(x0, y0));
        const double bottom = at(x0, y1) + fx * (at(x1, y1) - at(x0, y1));
        out[(static_cast<std::size_t>(r) * t.width + c) * 3 + ch] =
            static_cast<std::uint8_t>(std::lround(top + fy * (bottom - top)));
      }
    }
  }
  return out;
}

}  // namespace terralux::render
