// Reading terrains from and writing results to any raster format GDAL knows, keeping the
// input's georeferencing. Whole-raster reads; windowed reads come with the tile service.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <utility>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "engine/heightfield.h"

namespace terralux::geo {

// A file that cannot be read or written; the message names the file and the problem.
class RasterError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Where a raster lies: GDAL's geotransform and the CRS as WKT (empty for a local grid).
struct Georeference {
  // Always north up and west to east as terralux holds a raster: row 0 the northernmost,
  // g[1] > 0, g[5] < 0, no rotation terms.
  std::array<double, 6> geotransform = {0, 1, 0, 0, 0, -1};
  std::string wkt;
  bool geographic = false;  // CRS in degrees (cell sizes converted to metres on reading)
  // How the file itself lies: rows from south to north (a positive y pixel size, as some
  // numpy tools write), columns from east to west (a negative x one). Reads turn such a file
  // north up; GeoTIFF writes turn results back, so that each output pixel lies on its input's.
  bool rows_flipped = false, columns_flipped = false;
  // A global geographic file whose last column repeats its first (-180 and +180): held one
  // column narrower, closing east-west; GeoTIFF writes put the repeat back.
  bool repeated_column = false;
  bool hasCrs() const { return !wkt.empty(); }
  // The file's own geotransform for a raster of `width` x `height` (geotransform when
  // nothing is flipped).
  std::array<double, 6> fileGeotransform(int width, int height) const;
};

struct Terrain {
  Heightfield field;
  Georeference georef;
  // Geographic rasters: each row's metric cell size (metres; WGS 84 geodesic lengths at the
  // row's centre), for latitude-true horizons (engine/latitude_strips.h). Empty otherwise.
  std::vector<double> row_dx, row_dy;
  std::string description;  // where it came from, for logs
};

// Band 1 of any GDAL raster as heights in metres. Declared nodata and NaN become voids.
// Projected or local rasters take their cell size from the geotransform (metres); geographic
// ones (degrees) get the WGS 84 geodesic length of a cell at the raster's central latitude
// in `field`, and each row's own in row_dx, row_dy.
// Rotated geotransforms are refused.
Terrain readTerrain(const std::string& path);

// Paths of GDAL's virtual file systems (/vsicurl/, /vsis3/, /vsizip/, ...): read through GDAL,
// not files on this machine's disk.
bool isGdalVirtualPath(const std::string& path);
// Throws RasterError "PATH: no such file" for a local path that does not exist (a clearer
// line than GDAL's), "PATH: not a regular file" for a FIFO, device or socket (which would
// block the read); a virtual path is left for GDAL to open, and to name what went wrong.
void requireRaster(const std::string& path);

// Latitude and longitude (degrees, WGS 84) of the raster's centre; empty for a local grid.
std::optional<std::pair<double, double>> centreLatLon(const Georeference& georef, int width,
                                                      int height);

// Whether the raster's columns close around the globe: geographic, with longitudes spanning
// 360 degrees (to a millionth of a cell), so the column east of the last is the first.
bool wrapsEastWest(const Georeference& georef, int width);

// Meridian convergence at the raster's centre: the bearing of grid north (the raster's up
// direction) clockwise from true north, in degrees. A true azimuth A is grid azimuth A - gamma.
// 0 for geographic rasters and local grids; up to about 3 degrees inside a UTM zone.
double meridianConvergenceDeg(const Georeference& georef, int width, int height);

// How result rasters are written: the GDAL driver, "GTiff" or "COG" (Cloud Optimized GeoTIFF,
// for tile servers), and creation options KEY=VALUE as gdal_translate -co takes them; each
// replaces the default of the same key. Defaults: ZSTD level 1 with the floating-point
// predictor, tiled, on all cores (docs/terralux-bake.md has the codec measurements).
// GDAL's KEY=VALUE metadata items.
using MetadataItems = std::vector<std::pair<std::string, std::string>>;

struct WriteOptions {
  std::string format = "GTiff";
  std::vector<std::string> creation_options;
  // Set as the file is written (a COG cannot be edited afterwards without losing its layout):
  // on the dataset, and band_metadata[b] on band b + 1.
  MetadataItems metadata;
  std::vector<MetadataItems> band_metadata;
  // A per-dataset mask band (GDAL's GMF_PER_DATASET: 255 valid, 0 void), width * height bytes
  // north up as the bands, nonzero where valid; empty: none (voids are the bands' nodata).
  std::vector<std::uint8_t> valid_mask;
};

// Throws std::invalid_argument (one line naming the bad entry) for an unknown format, an
// entry that is not KEY=VALUE, or a value the driver's own option list refuses; unknown keys
// are refused too. Cheap: call it before any work.
void checkWriteOptions(const WriteOptions& options);

// One Float32 band per entry of `bands` (each width * height values, north up; NaN ->
// nodata), with band descriptions and the georeference, as GeoTIFF or COG per `options`,
// laid out as the input of `georef` was (Georeference: flipped rows or columns, a repeated
// column). Written to a
// temporary name and renamed, so a reader never sees half a file.
void writeGeoTiff(const std::string& path, int width, int height,
                  const std::vector<std::span<const float>>& bands,
                  const std::vector<std::string>& descriptions, const Georeference& georef,
                  const WriteOptions& options = {});

// GDAL's block cache down to kStreamingCacheBytes, unless GDAL_CACHEMAX says otherwise, for
// band-interleaved GeoTIFF output (the default): for a process whose reading is done, so that
// the tiles writeGeoTiff hands GDAL go on to the compressors (NUM_THREADS) and the file while
// later ones are copied in, instead of waiting in the cache for the end. Nothing for COG,
// whose driver copies from memory and reads its output back for the overviews (a small cache
// slowed it by 4 to 20 %), nor for INTERLEAVE=PIXEL, whose tiles are finished only by the
// last band. Global to GDAL: not for a process that still reads through it.
inline constexpr std::int64_t kStreamingCacheBytes = std::int64_t{8} << 20;
void streamRasterWrites(const WriteOptions& options);

// An 8-bit PNG with 1 (grey) or 3 (RGB) interleaved channels.
void writePng(const std::string& path, int width, int height, int channels,
              std::span<const std::uint8_t> pixels);

// The value written for NaN in float outputs, declared as the band's nodata.
inline constexpr double kNodata = -9999.0;

}  // namespace terralux::geo
