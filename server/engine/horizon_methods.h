// Internal: the per-direction kernels that the horizon methods are assembled from.
#pragma once

#include "engine/horizon.h"

namespace terralux::detail {

// Horizon angles (radians) of every sample along one azimuth, written to out[texel].
// Rays end at `max_distance` metres or the edge of the field.
void scanDirection(const Heightfield& field, double azimuth, double max_distance, double drop,
                   std::span<float> out, Executor& executor);
// Full distance, O(texels): convex-hull sweep along parallel lines.
void sweepDirection(const Heightfield& field, double azimuth, double drop, std::span<float> out,
                    Executor& executor);
// Several directions at once, sharing scratch memory (outputs[i] for azimuths[i]); only the
// terrain within maxDistance metres along each ray (infinity: the whole field).
void sweepDirections(const Heightfield& field, std::span<const double> azimuths, double drop,
                     std::span<const std::span<float>> outputs, Executor& executor,
                     double maxDistance = std::numeric_limits<double>::infinity());
// As sweepDirections, but only for the texels whose horizons can depend on the samples in
// `dirty` (their own ray or the lines they are blended from pass near them): those are
// written, value for value as a full sweep would; the rest of each output is left as it is.
// Returns the texels written, summed over directions. For edits of a few samples.
std::size_t sweepDirectionsSeeing(const Heightfield& field, std::span<const double> azimuths,
                                  double drop, std::span<const std::span<float>> outputs,
                                  const SampleRect& dirty, Executor& executor);
// The sweep's kernels: the best the CPU runs (AVX2 where it has it, and the finish in AVX-512
// where it has that), AVX2 alone, or the portable build of the same source; all give the same
// bits. For tests comparing them.
enum class SweepKernels { kBest, kAvx2, kPortable };
void useSweepKernels(SweepKernels kernels);
bool sweepKernelsAreAvx2();    // whether the sweep runs its AVX2 kernels now
bool sweepKernelsAreAvx512();  // whether its finish runs in AVX-512 now
// Sets mask[texel] to 1 for the texels that sweepDirectionsSeeing would write.
void markTexelsSeeing(const Heightfield& field, std::span<const double> azimuths,
                      const SampleRect& dirty, std::span<std::uint8_t> mask);

// The direction of `azimuth` in grid units per metre (x along columns = east, y along rows =
// south). Components within rounding of 0 (sin(pi) = 1e-16) are snapped to 0, so that rays
// along an edge of the grid stay on it.
inline void gridDirection(const Heightfield& f, double azimuth, double& vx, double& vy) {
  double sx = std::sin(azimuth), cy = std::cos(azimuth);
  if (std::fabs(sx) < 1e-12) sx = 0;
  if (std::fabs(cy) < 1e-12) cy = 0;
  vx = sx / f.dx();
  vy = -cy / f.dy();
}

// Bilinear height at continuous grid coordinates (x along columns, y along rows), which must
// lie in [0, width-1] x [0, height-1].
inline double bilinear(const Heightfield& f, double x, double y) {
  const int w = f.width(), h = f.height();
  int c = static_cast<int>(x), r = static_cast<int>(y);
  c = std::min(c, w - 2 < 0 ? 0 : w - 2);
  r = std::min(r, h - 2 < 0 ? 0 : h - 2);
  const double fx = w > 1 ? x - c : 0.0, fy = h > 1 ? y - r : 0.0;
  const int c1 = std::min(c + 1, w - 1), r1 = std::min(r + 1, h - 1);
  const double top = f.at(c, r) + fx * (f.at(c1, r) - f.at(c, r));
  const double bottom = f.at(c, r1) + fx * (f.at(c1, r1) - f.at(c, r1));
  return top + fy * (bottom - top);
}

// Distance (in units of the direction vector) from (x, y) to the edge of [0, w-1] x [0, h-1]
// along (vx, vy).
inline double distanceToEdge(double x, double y, double vx, double vy, int w, int h) {
  double t = std::numeric_limits<double>::infinity();
  if (vx > 0) t = std::min(t, (w - 1 - x) / vx);
  if (vx < 0) t = std::min(t, x / -vx);
  if (vy > 0) t = std::min(t, (h - 1 - y) / vy);
  if (vy < 0) t = std::min(t, y / -vy);
  return t;
}

}  // namespace terralux::detail
