#include "engine/adaptive.h"

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "engine/errors.h"
#include "engine/horizon_methods.h"

namespace terralux {

namespace {
constexpr double kExponent = 1.22;     // error ~ D^-1.22 along the sweep's Pareto front
constexpr double kMethodFloorDeg = 0.025;  // sweep against reference, per direction
constexpr int kPilotDirections = 32;
constexpr int kPilotPoints = 4;  // per side
// The estimate is right in the median and within 1.08 to 1.22 of the measured error for 95 %
// of tiles, so a plan aims below the tolerance by this factor (1.1 and 1.15 both kept 97 to
// 100 % of tiles within the tolerance on six DEMs; 1.0 kept 72 to 100 %).
constexpr double kMargin = 1.15;
// The far field's time per direction against the near sweep's, for a 128-sample tile with
// a 64-sample apron (26 % measured on N44W072 at 8, 16 and 32 directions).
constexpr double kFarCost = 0.25;

// A cheap horizon for the pilot: bilinear heights to the edge of the field at one-cell steps
// for the first 16 cells, then kPilotStepsPerOctave per doubling of the distance (as the far
// field steps): a seventh of referenceHorizon's samples across a 256-sample window.
constexpr int kPilotStepsPerOctave = 16;
double pilotHorizon(const Heightfield& f, int col, int row, double azimuth, double drop) {
  double vx, vy;
  detail::gridDirection(f, azimuth, vx, vy);
  const double limit = detail::distanceToEdge(col, row, vx, vy, f.width(), f.height());
  const double cell = std::min(f.dx(), f.dy()), z0 = f.at(col, row);
  double best = -std::numeric_limits<double>::infinity();
  for (double d = cell; d <= limit * (1 + 1e-12); d += std::max(cell, d / kPilotStepsPerOctave)) {
    const double x = std::clamp(col + vx * d, 0.0, f.width() - 1.0);
    const double y = std::clamp(row + vy * d, 0.0, f.height() - 1.0);
    best = std::max(best, (detail::bilinear(f, x, y) - z0 - drop * d * d) / d);
  }
  return std::atan(best);
}
}  // namespace

double estimatedError(double e16Deg, int directions) {
  const double interpolation = e16Deg * std::pow(16.0 / directions, kExponent);
  return std::hypot(interpolation, kMethodFloorDeg);
}

int directionsFor(double e16Deg, double toleranceDeg) {
  for (int d : kPlanDirections)
    if (estimatedError(e16Deg, d) * kMargin <= toleranceDeg) return d;
  return kPlanDirections.back();
}

double smallestTolerance(double e16Deg, int directions) {
  return estimatedError(e16Deg, directions) * kMargin;
}

TilePlan planTile(const Heightfield& near, int x0, int y0, int w, int h, double toleranceDeg,
                  double terrainMaxHeight, const HorizonOptions& options,
                  const FarFieldSource* far, Executor* executor) {
  if (!(toleranceDeg > 0)) throw InvalidInput("horizon tolerance must be > 0 degrees");
  return choosePlan(pilotTile(near, x0, y0, w, h, terrainMaxHeight, options, far, executor),
                    toleranceDeg);
}

TilePilot pilotTile(const Heightfield& near, int x0, int y0, int w, int h,
                    double terrainMaxHeight, const HorizonOptions& options,
                    const FarFieldSource* far, Executor* executor) {
  if (x0 < 0 || y0 < 0 || w <= 0 || h <= 0 || x0 + w > near.width() || y0 + h > near.height())
    throw InvalidInput("plan: region outside the near window");
  TilePilot pilot;
  // Flat, with nothing anywhere higher than its lowest sample: no horizon rises above any
  // texel's tangent plane, so there is nothing to compute.
  double lo = INFINITY, hi = -INFINITY;
  for (int r = y0; r < y0 + h; ++r)
    for (int c = x0; c < x0 + w; ++c) {
      lo = std::min<double>(lo, near.at(c, r));
      hi = std::max<double>(hi, near.at(c, r));
    }
  if (terrainMaxHeight <= lo + 1e-3 && hi - lo <= 1e-3) {
    pilot.flat = true;
    return pilot;
  }
  // Pilot: the horizons the tile's geometry will have, at 32 directions on a sparse grid of
  // the region; the odd directions are the midpoints of 16. Cheap rays (one-cell steps)
  // across the near window, then the far field beyond it: the far terrain decides much of
  // the error where the near relief is low (a pilot limited to 3 km was 1.5 to 2.5 times
  // low at the 95th percentile).
  HorizonOptions o = options;
  o.max_distance = std::numeric_limits<double>::infinity();
  FarFieldOptions pilotFar;
  if (far) {
    pilotFar = far->far;
    pilotFar.steps_per_octave = std::max(1, pilotFar.steps_per_octave / 2);
  }
  const int factor = far ? far->window_factor : 1;
  const double baseDx = near.dx() / factor, baseDy = near.dy() / factor;
  const int stepX = std::max(1, w / kPilotPoints), stepY = std::max(1, h / kPilotPoints);
  std::vector<std::pair<int, int>> points;
  for (int r = y0 + stepY / 2; r < y0 + h; r += stepY)
    for (int c = x0 + stepX / 2; c < x0 + w; c += stepX)
      if (!near.isVoid(c, r)) points.emplace_back(c, r);
  // Per point: the midpoint error of 16 directions with the far field and without, and
  // what leaving the far field out changes at the 32 directions.
  struct PointErrors {
    double withFar = 0, nearOnly = 0, farChange = 0;
  };
  std::vector<PointErrors> errors(points.size());
  const bool hasFar = far && far->levels && !far->levels->empty();
  InlineExecutor inlineExecutor;
  Executor& run = executor ? *executor : inlineExecutor;
  run.parallelFor(points.size(), [&](std::size_t begin, std::size_t end) {
    for (std::size_t p = begin; p < end; ++p) {
      const auto [c, r] = points[p];
      double all[kPilotDirections], nearOnly[kPilotDirections];
      for (int k = 0; k < kPilotDirections; ++k) {
        const double azimuth = 2 * kPi * k / kPilotDirections;
        const double a = pilotHorizon(near, c, r, azimuth, o.dropCoefficient());
        const double b = hasFar ? farHorizon(*far->levels, far->base_col + c * factor,
                                             far->base_row + r * factor, near.at(c, r),
                                             azimuth, baseDx, baseDy, factor, pilotFar, o)
                                : a;
        nearOnly[k] = std::max(a, 0.0);  // the tolerance's quantity
        all[k] = std::max(nearOnly[k], b);
      }
      PointErrors& e = errors[p];
      for (int k = 0; k < kPilotDirections; ++k) {
        e.farChange += (all[k] - nearOnly[k]) / kPilotDirections;
        if (k % 2 == 0) continue;
        const int next = (k + 1) % kPilotDirections;
        e.withFar += std::fabs(all[k] - 0.5 * (all[k - 1] + all[next])) / (kPilotDirections / 2);
        e.nearOnly += std::fabs(nearOnly[k] - 0.5 * (nearOnly[k - 1] + nearOnly[next])) /
                      (kPilotDirections / 2);
      }
    }
  });
  PointErrors mean;
  for (const PointErrors& e : errors) {
    mean.withFar += e.withFar / static_cast<double>(errors.size());
    mean.nearOnly += e.nearOnly / static_cast<double>(errors.size());
    mean.farChange += e.farChange / static_cast<double>(errors.size());
  }
  // Two thirds of the midpoint error is the mean over all azimuths (a parabola's between
  // its samples); degrees from here on.
  pilot.e16_deg = degrees(mean.withFar) * 2.0 / 3.0;
  pilot.e16_near_deg = degrees(mean.nearOnly) * 2.0 / 3.0;
  pilot.far_change_deg = degrees(mean.farChange);
  pilot.has_far = hasFar;
  return pilot;
}

namespace {
// The estimate of a configuration: without the far field its whole change is error, on top
// of the interpolation's.
double configEstimate(const TilePilot& p, int directions, bool withFar) {
  return withFar ? estimatedError(p.e16_deg, directions)
                 : estimatedError(p.e16_near_deg, directions) + p.far_change_deg;
}
}  // namespace

double smallestTolerance(const TilePilot& p) {
  double best = configEstimate(p, kPlanDirections.back(), true);
  if (p.has_far) best = std::min(best, configEstimate(p, kPlanDirections.back(), false));
  return best * kMargin;
}

TilePlan choosePlan(const TilePilot& pilot, double toleranceDeg) {
  if (!(toleranceDeg > 0)) throw InvalidInput("horizon tolerance must be > 0 degrees");
  TilePlan plan;
  if (pilot.flat) {
    plan.horizons = false;
    plan.directions = 0;
    return plan;
  }
  plan.e16_deg = pilot.e16_deg;
  if (const double smallest = smallestTolerance(pilot); toleranceDeg < smallest) {
    toleranceDeg = smallest;  // the same expression as below: the top configuration meets it
    plan.clamped_deg = smallest;
  }
  // The cheapest configuration whose estimate meets the tolerance with the margin; cost in
  // units of one direction of the near sweep (the far field adds kFarCost per direction).
  double bestCost = INFINITY;
  for (int d : kPlanDirections)
    for (bool withFar : {true, false}) {
      if (!withFar && !pilot.has_far) continue;
      const double cost = d * (1 + (withFar && pilot.has_far ? kFarCost : 0.0));
      const double estimate = configEstimate(pilot, d, withFar);
      if (estimate * kMargin > toleranceDeg || cost >= bestCost) continue;
      bestCost = cost;
      plan.directions = d;
      plan.far_field = withFar && pilot.has_far;
      plan.estimate_deg = estimate;
    }
  if (!std::isfinite(bestCost)) {  // nothing meets it (not reached after the clamp)
    plan.directions = kPlanDirections.back();
    plan.far_field = pilot.has_far;
    plan.estimate_deg = estimatedError(pilot.e16_deg, plan.directions);
  }
  return plan;
}

}  // namespace terralux
