#include "geo/raster_io.h"

#include "geo/gdal_util.h"
#include "geo/raster_source.h"

#include <cpl_conv.h>
#include <cpl_error.h>
#include <cpl_string.h>
#include <gdal_priv.h>
#include <ogr_spatialref.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <mutex>
#include <utility>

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
    // A remote raster (/vsicurl/, /vsis3/, ...) whose store stops answering fails its read
    // within seconds rather than never: a connection within 10 s, and no transfer under a
    // byte a second for 10 s (GDAL's defaults wait for ever). GDAL_HTTP_* settings override.
    for (const auto& [key, value] : {std::pair{"GDAL_HTTP_CONNECTTIMEOUT", "10"},
                                     std::pair{"GDAL_HTTP_LOW_SPEED_TIME", "10"},
                                     std::pair{"GDAL_HTTP_LOW_SPEED_LIMIT", "1"}})
      if (!CPLGetConfigOption(key, nullptr)) CPLSetConfigOption(key, value);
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

using detail::DatasetPtr;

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

std::array<double, 6> Georeference::fileGeotransform(int width, int height) const {
  std::array<double, 6> g = geotransform;
  if (columns_flipped) {
    g[0] += g[1] * width;
    g[1] = -g[1];
  }
  if (rows_flipped) {
    g[3] += g[5] * height;
    g[5] = -g[5];
  }
  return g;
}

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

bool isGdalVirtualPath(const std::string& path) { return path.rfind("/vsi", 0) == 0; }

void requireRaster(const std::string& path) {
  if (isGdalVirtualPath(path)) return;
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (!std::filesystem::exists(status)) throw RasterError(path + ": no such file");
  // A FIFO or a device would block GDAL's open or read for ever; some formats are folders.
  if (!std::filesystem::is_regular_file(status) && !std::filesystem::is_directory(status))
    throw RasterError(path + ": not a regular file");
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

bool wrapsEastWest(const Georeference& georef, int width) {
  const double cell = std::fabs(georef.geotransform[1]);
  return georef.geographic && std::fabs(cell * width - 360.0) <= 1e-6 * cell;
}

// meridianConvergenceDeg: geo/convergence.cpp, beside the convergence across a raster.

namespace {

// The defaults, per driver. ZSTD level 1 with the floating-point predictor wrote bigtujunga's
// 16 horizon bands faster than DEFLATE level 1 and as small; INTERLEAVE=BAND lets each band
// go out as it is written instead of waiting in the block cache for all 16
// (docs/terralux-bake.md, "Output").
const std::vector<std::string>& defaultCreationOptions(const std::string& format) {
  static const std::vector<std::string> gtiff = {
      "COMPRESS=ZSTD", "ZSTD_LEVEL=1", "PREDICTOR=3", "INTERLEAVE=BAND",
      "TILED=YES",     "NUM_THREADS=ALL_CPUS",      "BIGTIFF=IF_SAFER"};
  static const std::vector<std::string> cog = {"COMPRESS=ZSTD", "LEVEL=1", "PREDICTOR=YES",
                                               "NUM_THREADS=ALL_CPUS", "BIGTIFF=IF_SAFER"};
  return format == "COG" ? cog : gtiff;
}

// GDAL's string list of the defaults with the user's entries replacing them key by key.
struct CreationOptions {
  char** list = nullptr;
  CreationOptions(const WriteOptions& o) {
    for (const auto& kv : defaultCreationOptions(o.format)) list = CSLAddString(list, kv.c_str());
    for (const auto& kv : o.creation_options) {
      const auto eq = kv.find('=');
      if (eq == std::string::npos || eq == 0)
        throw std::invalid_argument("creation option '" + kv + "' is not KEY=VALUE");
      list = CSLSetNameValue(list, kv.substr(0, eq).c_str(), kv.substr(eq + 1).c_str());
    }
  }
  ~CreationOptions() { CSLDestroy(list); }
  CreationOptions(const CreationOptions&) = delete;
  CreationOptions& operator=(const CreationOptions&) = delete;
};

GDALDriver* driverFor(const std::string& format) {
  if (format != "GTiff" && format != "COG")
    throw std::invalid_argument("unknown output format '" + format + "' (known: GTiff, COG)");
  GDALDriver* driver = GetGDALDriverManager()->GetDriverByName(format.c_str());
  if (!driver) throw RasterError("GDAL has no " + format + " driver");
  return driver;
}

// The first message GDAL gives while `f` runs (GDAL's validation warns once per bad entry).
template <class F>
std::string firstGdalMessage(F&& f) {
  std::string first;
  CPLPushErrorHandlerEx(
      [](CPLErr, CPLErrorNum, const char* msg) {
        auto* out = static_cast<std::string*>(CPLGetErrorHandlerUserData());
        if (out->empty() && msg) *out = msg;
      },
      &first);
  f();
  CPLPopErrorHandler();
  return first;
}

// A band's values with NaN as the declared nodata, laid out as the input file was: rows and
// columns turned back where it was south up or east to west, the repeated column put back.
void withNodata(std::span<const float> in, int width, int height, const Georeference& georef,
                std::vector<float>& out) {
  const int fileWidth = width + (georef.repeated_column ? 1 : 0);
  out.resize(static_cast<std::size_t>(fileWidth) * height);
  for (int r = 0; r < height; ++r) {
    const int fr = georef.rows_flipped ? height - 1 - r : r;
    float* row = out.data() + static_cast<std::size_t>(fr) * fileWidth;
    for (int c = 0; c < width; ++c) {
      const int fc = georef.columns_flipped ? width - 1 - c : c;
      const float v = in[static_cast<std::size_t>(r) * width + c];
      row[fc] = std::isfinite(v) ? v : static_cast<float>(kNodata);
    }
    if (georef.repeated_column) row[width] = row[0];
  }
}

void describe(GDALDataset& ds, const std::vector<std::string>& descriptions,
              const Georeference& georef) {
  double gt[6];
  const auto file = georef.fileGeotransform(ds.GetRasterXSize(), ds.GetRasterYSize());
  std::copy(file.begin(), file.end(), gt);
  ds.SetGeoTransform(gt);
  if (georef.hasCrs()) ds.SetProjection(georef.wkt.c_str());
  for (int b = 0; b < ds.GetRasterCount(); ++b) {
    GDALRasterBand* band = ds.GetRasterBand(b + 1);
    if (static_cast<std::size_t>(b) < descriptions.size())
      band->SetDescription(descriptions[b].c_str());
    band->SetNoDataValue(kNodata);
  }
}

}  // namespace

void checkWriteOptions(const WriteOptions& o) {
  registerGdal();
  GDALDriver* driver = driverFor(o.format);
  const CreationOptions options(o);
  int ok = TRUE;
  const std::string why =
      firstGdalMessage([&] { ok = GDALValidateCreationOptions(driver, options.list); });
  if (!ok) throw std::invalid_argument("creation options: " + why);
}

void writeGeoTiff(const std::string& path, int width, int height,
                  const std::vector<std::span<const float>>& bands,
                  const std::vector<std::string>& descriptions, const Georeference& georef,
                  const WriteOptions& o) {
  registerGdal();
  GDALDriver* driver = driverFor(o.format);
  const CreationOptions options(o);
  const int count = static_cast<int>(bands.size());
  const int fileWidth = width + (georef.repeated_column ? 1 : 0);  // as the input file
  writeAtomically(path, [&](const std::string& tmp) {
    CPLErrorReset();  // the check after FlushCache is about this write only
    std::vector<float> values;
    auto fail = [&](const std::string& what) {
      return RasterError(path + ": " + what + ": " + lastGdalError());
    };
    // Georeference, descriptions, nodata and every band's values (NaN as nodata).
    auto fill = [&](GDALDataset& ds) {
      describe(ds, descriptions, georef);
      for (const auto& [key, value] : o.metadata) ds.SetMetadataItem(key.c_str(), value.c_str());
      for (std::size_t b = 0; b < o.band_metadata.size() && b < bands.size(); ++b)
        for (const auto& [key, value] : o.band_metadata[b])
          ds.GetRasterBand(static_cast<int>(b) + 1)->SetMetadataItem(key.c_str(), value.c_str());
      for (int b = 0; b < count; ++b) {
        withNodata(bands[b], width, height, georef, values);
        if (ds.GetRasterBand(b + 1)->RasterIO(GF_Write, 0, 0, fileWidth, height, values.data(),
                                              fileWidth, height, GDT_Float32, 0, 0) != CE_None)
          throw fail("cannot write band " + std::to_string(b + 1));
      }
      if (o.valid_mask.empty()) return;
      if (o.valid_mask.size() != static_cast<std::size_t>(width) * height)
        throw RasterError(path + ": the mask band's size is not the bands'");
      // Laid out as the bands are (withNodata): 1 valid, NaN void, then to bytes.
      std::vector<float> valid(o.valid_mask.size());
      for (std::size_t i = 0; i < valid.size(); ++i) valid[i] = o.valid_mask[i] ? 1.0f : NAN;
      withNodata(valid, width, height, georef, values);
      std::vector<std::uint8_t> bytes(values.size());
      for (std::size_t i = 0; i < bytes.size(); ++i) bytes[i] = values[i] == 1.0f ? 255 : 0;
      // Inside the file, not a .msk beside its temporary name.
      CPLSetThreadLocalConfigOption("GDAL_TIFF_INTERNAL_MASK", "YES");
      const CPLErr created = ds.CreateMaskBand(GMF_PER_DATASET);
      CPLSetThreadLocalConfigOption("GDAL_TIFF_INTERNAL_MASK", nullptr);
      if (created != CE_None ||
          ds.GetRasterBand(1)->GetMaskBand()->RasterIO(GF_Write, 0, 0, fileWidth, height,
                                                       bytes.data(), fileWidth, height,
                                                       GDT_Byte, 0, 0) != CE_None)
        throw fail("cannot write the mask band");
    };
    if (o.format == "COG") {
      // The COG driver only copies: the bands go to memory first, and GDAL lays them out
      // (tiles, overviews, then the data, headers first) as it copies.
      GDALDriver* mem = GetGDALDriverManager()->GetDriverByName("MEM");
      if (!mem) throw RasterError("GDAL has no MEM driver");
      DatasetPtr src(mem->Create("", fileWidth, height, count, GDT_Float32, nullptr));
      if (!src) throw fail("cannot create in memory");
      fill(*src);
      DatasetPtr out(
          driver->CreateCopy(tmp.c_str(), src.get(), FALSE, options.list, nullptr, nullptr));
      if (!out) throw fail("cannot write COG");
      return;
    }
    DatasetPtr ds(driver->Create(tmp.c_str(), fileWidth, height, count, GDT_Float32, options.list));
    if (!ds) throw fail("cannot create");
    fill(*ds);
    ds->FlushCache();
    if (CPLGetLastErrorType() >= CE_Failure) throw RasterError(path + ": " + lastGdalError());
  });
}

void streamRasterWrites(const WriteOptions& o) {
  registerGdal();
  if (o.format == "COG" || CPLGetConfigOption("GDAL_CACHEMAX", nullptr)) return;
  // writeGeoTiff writes a band at a time: only band-interleaved tiles are finished when they
  // leave the cache. A pixel-interleaved tile holds every band, and evicted half-written it
  // is read back and appended again for each band (bigtujunga's 16 bands: 3.9 s and 352 MB
  // against 0.67 s and 39 MB with the cache kept).
  const CreationOptions options(o);
  const char* interleave = CSLFetchNameValue(options.list, "INTERLEAVE");
  if (interleave && EQUAL(interleave, "BAND")) GDALSetCacheMax64(kStreamingCacheBytes);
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
