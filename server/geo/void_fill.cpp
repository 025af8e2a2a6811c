#include "geo/void_fill.h"

#include <gdal_alg.h>
#include <gdal_priv.h>

#include <cmath>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>

#include "engine/errors.h"
#include "geo/gdal_util.h"

namespace terralux::geo {

void validate(const VoidFill& fill) {
  if (!(fill.max_distance > 0 && fill.max_distance <= 10000))
    throw InvalidInput("void fill: max_distance must be in (0, 10000] samples, got " +
                       std::to_string(fill.max_distance));
  if (fill.smoothing_iterations < 0 || fill.smoothing_iterations > 100)
    throw InvalidInput("void fill: smoothing_iterations must be in [0, 100], got " +
                       std::to_string(fill.smoothing_iterations));
}

namespace {

using Dataset = detail::DatasetPtr;

Dataset memoryDataset(int width, int height, GDALDataType type) {
  GDALDriver* mem = GetGDALDriverManager()->GetDriverByName("MEM");
  if (!mem) throw std::runtime_error("GDAL has no MEM driver");
  Dataset d(mem->Create("", width, height, 1, type, nullptr));
  if (!d) throw std::runtime_error("void fill: " + detail::lastGdalError());
  return d;
}

}  // namespace

std::int64_t fillVoids(std::vector<float>& heights, int width, int height, const VoidFill& fill) {
  validate(fill);
  if (width <= 0 || height <= 0 ||
      heights.size() != static_cast<std::size_t>(width) * static_cast<std::size_t>(height))
    throw InvalidInput("void fill: the grid's size does not match its samples");
  std::vector<std::uint8_t> valid(heights.size());
  std::int64_t voids = 0;
  for (std::size_t i = 0; i < heights.size(); ++i) {
    valid[i] = std::isfinite(heights[i]) ? 255 : 0;
    voids += valid[i] == 0;
  }
  if (voids == 0) return 0;
  detail::registerGdal();
  // GDAL reads voids from an explicit mask band (not a nodata value), so that every
  // non-finite height is one and no height is mistaken for one.
  Dataset target = memoryDataset(width, height, GDT_Float32);
  Dataset mask = memoryDataset(width, height, GDT_Byte);
  GDALRasterBand* t = target->GetRasterBand(1);
  GDALRasterBand* m = mask->GetRasterBand(1);
  // GDAL leaves a void it cannot reach as it was (it keeps the mask it was given), so voids
  // go in as a value no terrain has, and what still holds it comes out as a void.
  constexpr float kUnfilled = -3.0e38f;
  for (std::size_t i = 0; i < heights.size(); ++i)
    if (!valid[i]) heights[i] = kUnfilled;
  if (t->RasterIO(GF_Write, 0, 0, width, height, heights.data(), width, height, GDT_Float32, 0,
                  0, nullptr) != CE_None ||
      m->RasterIO(GF_Write, 0, 0, width, height, valid.data(), width, height, GDT_Byte, 0, 0,
                  nullptr) != CE_None)
    throw std::runtime_error("void fill: " + detail::lastGdalError());
  // Its work files in memory: by default GDAL writes three GeoTIFFs to CPL_TMPDIR or the
  // current folder, which a server may not be able to write.
  char* options[] = {const_cast<char*>("TEMP_FILE_DRIVER=MEM"), nullptr};
  if (GDALFillNodata(t, m, fill.max_distance, 0, fill.smoothing_iterations, options, nullptr,
                     nullptr) != CE_None)
    throw std::runtime_error("void fill: " + detail::lastGdalError());
  if (t->RasterIO(GF_Read, 0, 0, width, height, heights.data(), width, height, GDT_Float32, 0,
                  0, nullptr) != CE_None)
    throw std::runtime_error("void fill: " + detail::lastGdalError());
  std::int64_t left = 0;
  for (std::size_t i = 0; i < heights.size(); ++i)
    if (!valid[i] && heights[i] == kUnfilled) {
      heights[i] = std::numeric_limits<float>::quiet_NaN();
      ++left;
    }
  return voids - left;
}

}  // namespace terralux::geo
