// Void filling as GDAL does it (GDALFillNodata, gdal_fillnodata.py): each void sample takes
// the inverse-distance-weighted mean of the nearest valid samples found along the four
// quadrants' search lines within a search distance, then the filled samples are smoothed
// with a 3x3 low-pass filter that many times. Voids farther than the distance from any
// valid sample stay voids. This is the fill a DEM's users know from GIS tools; the engine's
// own fill (Heightfield::fillVoids) only keeps rays off NaN and is never shown.
#pragma once

#include <cstdint>
#include <vector>

namespace terralux::geo {

struct VoidFill {
  // Search distance in samples (gdal_fillnodata.py -md): (0, 10000]. Default 100, as GDAL's.
  double max_distance = 100;
  // 3x3 smoothing passes over the filled samples (-si): [0, 100]. Default 0, as GDAL's.
  int smoothing_iterations = 0;
  auto operator<=>(const VoidFill&) const = default;
};

// Throws InvalidInput naming the field for a value outside the ranges above.
void validate(const VoidFill& fill);

// Fills the non-finite samples of a width x height row-major grid in place with GDAL's
// algorithm and `fill`'s parameters. Returns how many voids were filled; voids beyond the
// search distance stay NaN. A grid without voids is left alone (and costs one pass).
std::int64_t fillVoids(std::vector<float>& heights, int width, int height, const VoidFill& fill);

}  // namespace terralux::geo
