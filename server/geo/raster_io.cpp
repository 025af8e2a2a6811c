#include "geo/raster_io.h"

#include "geo/gdal_util.h"
#include "geo/raster_source.h"

#include <cpl_conv.h>
#include <cpl_error.h>
#include <gdal_priv.h>
#include <ogr_spatialref.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <mutex>

namespace terralux::geo {

namespace detail {

void registerGdal() {
  static std::once_flag once;
  std::call_once(once, [] {
    GDALAllRegister();
    CPLSetErrorHandler(CPLQuietErrorHandler);  // errors reach the user through exceptions
    // GDAL's block cache defaults to 5 % of RAM; windowed reads need far less, and a server's
    // memory should be bounded by its own options. GDAL_CACHEMAX still overrides.
    if (!CPLGetConfigOption("GDAL_CACHEMAX", nullptr)) GDALSetCacheMax64(std::int64_t{128} << 20);
  });
}

std::string lastGdalError() {
  const char* msg = CPLGetLastErrorMsg();
  return msg && *msg ? msg : "unknown GDAL error";
}

}  // namespace detail

namespace {

using detail::lastGdalError;
using detail::registerGdal;

struct DatasetCloser {
  void operator()(GDALDataset* d) const { GDALClose(d); }
};
using DatasetPtr = std::unique_ptr<GDALDataset, DatasetCloser>;

// Writes through a temporary file in the same folder and renames it into place.
template <class Write>
void writeAtomically(const std::string& path, Write&& write) {
  const std::string tmp = path + ".tmp";
  try {
    write(tmp);
  } catch (...) {
    std::remove(tmp.c_str());
    throw;
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::remove(tmp.c_str());
    throw RasterError(path + ": cannot move into place: " + ec.message());
  }
}

}  // namespace

Terrain readTerrain(const std::string& path) {
  const RasterSource source(path);
  Terrain t;
  t.description = path;
  t.georef = source.georef();
  t.field = source.read(0, 0, source.width(), source.height());
  if (t.georef.geographic)
    for (int r = 0; r < source.height(); ++r) {
      const auto [dx, dy] = source.cellSizeAtRow(r + 0.5);
      t.row_dx.push_back(dx);
      t.row_dy.push_back(dy);
    }
  return t;
}

std::optional<std::pair<double, double>> centreLatLon(const Georeference& georef, int width,
                                                      int height) {
  if (!georef.hasCrs()) return std::nullopt;
  const auto& g = georef.geotransform;
  double x = g[0] + g[1] * width / 2.0, y = g[3] + g[5] * height / 2.0;
  OGRSpatialReference src, wgs84;
  if (src.importFromWkt(georef.wkt.c_str()) != OGRERR_NONE) return std::nullopt;
  wgs84.importFromEPSG(4326);
  src.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  wgs84.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);  // x = longitude
  std::unique_ptr<OGRCoordinateTransformation> t(OGRCreateCoordinateTransformation(&src, &wgs84));
  if (!t || !t->Transform(1, &x, &y)) return std::nullopt;
  return std::make_pair(y, x);
}

// meridianConvergenceDeg: geo/convergence.cpp, beside the convergence across a raster.

void writeGeoTiff(const std::string& path, int width, int height,
                  const std::vector<std::span<const float>>& bands,
                  const std::vector<std::string>& descriptions, const Georeference& georef) {
  registerGdal();
  writeAtomically(path, [&](const std::string& tmp) {
    GDALDriver* driver = GetGDALDriverManager()->GetDriverByName("GTiff");
    if (!driver) throw RasterError("GDAL has no GTiff driver");
    // DEFLATE at its fastest level, on all cores: float horizons compress by a fifth at any
    // level, and the default level took 2.5 times as long as the horizons themselves.
    const char* options[] = {"COMPRESS=DEFLATE", "PREDICTOR=3", "ZLEVEL=1", "NUM_THREADS=ALL_CPUS",
                             "TILED=YES", "BIGTIFF=IF_SAFER", nullptr};
    DatasetPtr ds(driver->Create(tmp.c_str(), width, height, static_cast<int>(bands.size()),
                                 GDT_Float32, const_cast<char**>(options)));
    if (!ds) throw RasterError(path + ": cannot create: " + lastGdalError());
    double gt[6];
    std::copy(georef.geotransform.begin(), georef.geotransform.end(), gt);
    ds->SetGeoTransform(gt);
    if (georef.hasCrs()) ds->SetProjection(georef.wkt.c_str());
    std::vector<float> row(static_cast<std::size_t>(width) * height);
    for (std::size_t b = 0; b < bands.size(); ++b) {
      GDALRasterBand* band = ds->GetRasterBand(static_cast<int>(b) + 1);
      if (b < descriptions.size()) band->SetDescription(descriptions[b].c_str());
      band->SetNoDataValue(kNodata);
      for (std::size_t i = 0; i < row.size(); ++i)
        row[i] = std::isfinite(bands[b][i]) ? bands[b][i] : static_cast<float>(kNodata);
      if (band->RasterIO(GF_Write, 0, 0, width, height, row.data(), width, height, GDT_Float32,
                         0, 0) != CE_None)
        throw RasterError(path + ": cannot write band " + std::to_string(b + 1) + ": " +
                          lastGdalError());
    }
    ds->FlushCache();
    if (CPLGetLastErrorType() >= CE_Failure) throw RasterError(path + ": " + lastGdalError());
  });
}

void writePng(const std::string& path, int width, int height, int channels,
              std::span<const std::uint8_t> pixels) {
  registerGdal();
  writeAtomically(path, [&](const std::string& tmp) {
    GDALDriver* mem = GetGDALDriverManager()->GetDriverByName("MEM");
    GDALDriver* png = GetGDALDriverManager()->GetDriverByName("PNG");
    if (!mem || !png) throw RasterError("GDAL lacks the MEM or PNG driver");
    DatasetPtr src(mem->Create("", width, height, channels, GDT_Byte, nullptr));
    if (src->RasterIO(GF_Write, 0, 0, width, height, const_cast<std::uint8_t*>(pixels.data()),
                      width, height, GDT_Byte, channels, nullptr, channels, channels * width,
                      1) != CE_None)
      throw RasterError(path + ": " + lastGdalError());
    DatasetPtr out(png->CreateCopy(tmp.c_str(), src.get(), FALSE, nullptr, nullptr, nullptr));
    if (!out) throw RasterError(path + ": cannot write PNG: " + lastGdalError());
  });
  std::remove((path + ".aux.xml").c_str());  // PNG side-car GDAL may leave; not needed
}

}  // namespace terralux::geo
