// The first held coarse level of a windowed terrain, read before it serves. Rasters up to a
// size read every base sample (halved exactly, as the levels read per tile are); larger ones
// are sampled, from their overviews or one base sample in 2^L, so that a terrain of any size
// serves within seconds of start instead of after reading the whole raster.
#pragma once

#include <cstdint>
#include <functional>
#include <utility>

#include "engine/heightfield.h"
#include "geo/raster_source.h"

namespace terralux::service {

// Samples [x0, x0 + w) x [y0, y0 + h) of a level.
struct Window {
  int x0, y0, w, h;
};

// Window `w` of level `level` straight from the raster: the base samples under it and one
// level-sample beyond on each side (clipped to the raster), halved `level` times. The margin
// makes every sample inside the window equal to halving the whole raster.
// `range`, when given, is widened to the valid base heights read.
// `wraps`: the raster closes east-west (geo::wrapsEastWest) and the level is of whole base
// cells; then the window may run past either side, and halving crosses the seam.
Heightfield readLevelWindow(const geo::RasterSource& raster, int level, const Window& w,
                            std::pair<double, double>* range = nullptr, bool wraps = false);

// Window `w` of level `level` as a tile's clipmap reads it: readLevelWindow while that reads
// at most maxBaseCells base samples, else the same samples as the held coarse levels of a
// large raster (its overview of the level's size, or one base sample in 2^L). So that no
// tile of a raster of any size reads more than about maxBaseCells per level: without it
// a level-0 tile of the globe read windows of 41,000 x 41,000 base samples (15 GiB).
Heightfield readClipmapWindow(const geo::RasterSource& raster, int level, const Window& w,
                              std::int64_t maxBaseCells, bool wraps = false);

// Columns [x0, x0 + w) of a level `width` samples wide that closes east-west (its column c
// is column c mod width), joined from runs of columns that lie inside it, read(x, n) each.
Heightfield joinWrapped(int x0, int w, int width,
                        const std::function<Heightfield(int x, int n)>& read);

enum class CoarseSource {
  kHalved,    // every base sample, halved: equal to halving the whole raster
  kOverview,  // the raster's overview of the level's size (GDAL's resampling)
  kSampled,   // base sample (j 2^L, i 2^L) of each level sample (j, i)
};
const char* describe(CoarseSource source);

struct CoarseLevel {
  Heightfield field;
  CoarseSource source = CoarseSource::kHalved;
  // The valid heights seen: of every base sample (kHalved), else of the level's samples
  // (a peak between samples is missed). Infinite when all were voids.
  std::pair<double, double> range;
};

// Level `level` of the raster, of `width` x `height` samples of dx x dy metres: kHalved when
// the raster has at most wholeReadCells cells, else kOverview or kSampled.
CoarseLevel readCoarseLevel(const geo::RasterSource& raster, int level, int width, int height,
                            double dx, double dy, std::int64_t wholeReadCells);

}  // namespace terralux::service
