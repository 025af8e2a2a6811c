#include "engine/adaptive.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "engine/errors.h"

namespace terralux {

namespace {
constexpr double kExponent = 1.22;     // error ~ D^-1.22 along the sweep's Pareto front
constexpr double kMethodFloorDeg = 0.025;  // sweep against reference, per direction
constexpr int kPilotDirections = 32;
// The estimate is right in the median (measured / estimated 0.96 to 1.08 on four DEMs), so
// a plan aims below the tolerance by this factor for 95 % of tiles to meet it.
constexpr double kMargin = 1.8;
}  // namespace

double estimatedError(double e16Deg, int directions) {
  const double interpolation = e16Deg * std::pow(16.0 / directions, kExponent);
  return std::hypot(interpolation, kMethodFloorDeg);
}

TilePlan planTile(const Heightfield& near, int x0, int y0, int w, int h, double toleranceDeg,
                  double terrainMaxHeight) {
  if (!(toleranceDeg > 0)) throw InvalidInput("horizon tolerance must be > 0 degrees");
  TilePlan plan;
  // Flat, with nothing anywhere higher than its lowest sample: no horizon rises above any
  // texel's tangent plane, so there is nothing to compute.
  double lo = INFINITY, hi = -INFINITY;
  for (int r = y0; r < y0 + h; ++r)
    for (int c = x0; c < x0 + w; ++c) {
      lo = std::min<double>(lo, near.at(c, r));
      hi = std::max<double>(hi, near.at(c, r));
    }
  if (terrainMaxHeight <= lo + 1e-3 && hi - lo <= 1e-3) {
    plan.horizons = false;
    plan.directions = 0;
    return plan;
  }
  // Pilot: reference rays at 32 directions on a sparse grid of the region, within the near
  // window; the odd directions are the midpoints of 16.
  // Cheap rays: one-cell steps to 3 km (at least 48 cells). The interpolation error is set by the nearby
  // relief; a full-length quarter-cell pilot cost more than the sweep it was choosing for.
  HorizonOptions o;
  o.reference_step = 1.0;
  o.max_distance = std::max(3000.0, 48 * std::min(near.dx(), near.dy()));
  const int step = std::max(4, std::min(w, h) / 4);  // 4 x 4 pilot points
  std::vector<double> perPoint;
  for (int r = y0 + step / 2; r < y0 + h; r += step)
    for (int c = x0 + step / 2; c < x0 + w; c += step) {
      if (near.isVoid(c, r)) continue;
      double hz[kPilotDirections];
      for (int k = 0; k < kPilotDirections; ++k)
        hz[k] = referenceHorizon(near, c, r, 2 * kPi * k / kPilotDirections, o);
      // A ray that leaves the terrain at once sees nothing (-90 degrees): next to one that
      // sees the ground, the midpoint error is that of missing data, not of too few
      // directions (it made edge tiles ask for 96 or 128), so such triples are left out.
      double sum = 0;
      int counted = 0;
      const auto none = [](double a) { return a <= -kHalfPi + 1e-6; };
      for (int k = 1; k < kPilotDirections; k += 2) {
        const double before = hz[k - 1], after = hz[(k + 1) % kPilotDirections];
        if (none(before) || none(hz[k]) || none(after)) continue;
        sum += std::fabs(hz[k] - 0.5 * (before + after));
        ++counted;
      }
      if (counted > 0) perPoint.push_back(sum / counted);
    }
  // A point beside a cliff says little of the tile's mean: the largest quarter is left out.
  std::sort(perPoint.begin(), perPoint.end());
  const std::size_t keep = perPoint.size() - perPoint.size() / 4;
  double mean = 0;
  for (std::size_t i = 0; i < keep; ++i) mean += perPoint[i];
  const double e16 = keep ? degrees(mean / static_cast<double>(keep)) * 2.0 / 3.0 : 0.0;
  for (int d : {4, 6, 8, 12, 16, 24, 32, 48, 64, 96, 128}) {
    plan.directions = d;
    plan.estimate_deg = estimatedError(e16, d);
    if (plan.estimate_deg * kMargin <= toleranceDeg) break;
  }
  return plan;
}

}  // namespace terralux
