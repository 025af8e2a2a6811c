// Adaptive quality: the cheapest horizon configuration for a tile that meets a requested
// horizon tolerance, chosen from a small pilot computation on the tile itself, with an
// estimate of the error that the choice leaves.
//
// The tolerance bounds the mean error, over the tile's texels and all azimuths, of the
// horizon above the horizontal, max(h, 0): what sky light and a sun above the horizon see.
// (A horizon below the horizontal lies under every sky sector and every sun above it.)
#pragma once

#include <array>
#include <vector>

#include "engine/errors.h"
#include "engine/executor.h"
#include "engine/far_field.h"
#include "engine/heightfield.h"
#include "engine/horizon.h"

namespace terralux {

// The direction counts a plan chooses from: steps of 1.11 to 1.25 (steps of 1.5 made most
// tiles pay up to half as much again as they needed).
inline constexpr std::array<int, 22> kPlanDirections = {4,  5,  6,  7,  8,  9,  10, 12,
                                                        14, 16, 20, 24, 28, 32, 40, 48,
                                                        56, 64, 80, 96, 112, 128};

struct TilePlan {
  bool horizons = true;   // false: flat, and nothing anywhere rises above it
  int directions = 16;    // one of kPlanDirections
  bool far_field = true;  // false: the near window alone (what lies beyond changes little)
  double estimate_deg = 0;  // expected mean error of max(h, 0) at any azimuth, degrees
  double e16_deg = 0;       // the pilot's error of 16 directions with the far field
  // > 0: the tolerance asked for was below what the most directions can give this tile, so
  // it was planned for this, the smallest it can meet (the method's floor and the ladder's top)
  double clamped_deg = 0;
};

// What a plan is chosen from, for any tolerance: the pilot's errors on one tile. Kept per
// tile, so that requests with different tolerances share one pilot.
struct TilePilot {
  bool flat = false;     // flat, and nothing anywhere rises above it
  bool has_far = false;  // a far field lies beyond the near window
  double e16_deg = 0;       // midpoint error of 16 directions with the far field
  double e16_near_deg = 0;  // the same without it
  double far_change_deg = 0;  // mean change the far field makes
};

// Where the tile's far field will come from, as nearAndFarHorizons takes it: the near
// window's sample (0, 0) is base sample (base_col, base_row), window_factor base samples
// per window sample, levels finest first.
struct FarFieldSource {
  const std::vector<HeightLevel>* levels = nullptr;
  double base_col = 0, base_row = 0;
  int window_factor = 1;
  FarFieldOptions far;
};

// Plans the region [x0, x0 + w) x [y0, y0 + h) of `near` (its window with an apron).
// terrainMaxHeight: the highest point of the whole terrain (for the flat-tile test).
// options: curvature as the tile's geometry will use it. far: the far field the geometry
// will add (none: the near window is all there is). The pilot's rays run on `executor`.
// The estimate: a pilot at 32 directions on 4 x 4 points of the region, with the horizons
// the geometry will see (cheap reference rays across the near window, then the far field),
// gives the interpolation error of 16 directions, e16: two thirds of the mean midpoint
// error of max(h, 0). Other counts scale as (16 / D)^1.22 (the slope of the sweep's front
// in docs/speed-accuracy.md), and the sweep's own per-direction error, 0.025 degrees, adds in
// quadrature. Leaving the far field out adds the pilot's mean change from it. The plan is
// the cheapest configuration (directions, far field or not) whose estimate is below the
// tolerance divided by a margin of 1.15: measured / estimated was 0.97 in the median over
// six DEMs and 1.08 to 1.22 at the 95th percentile (docs/speed-accuracy.md).
TilePlan planTile(const Heightfield& near, int x0, int y0, int w, int h, double toleranceDeg,
                  double terrainMaxHeight, const HorizonOptions& options = {},
                  const FarFieldSource* far = nullptr, Executor* executor = nullptr);
// planTile in two halves: the pilot (the costly part, independent of the tolerance) and
// the choice for a tolerance. A tolerance below smallestTolerance(pilot) is clamped to it
// (TilePlan::clamped_deg says so): no plan can do better, and clamping makes every such
// request share the one plan at the ladder's top.
TilePilot pilotTile(const Heightfield& near, int x0, int y0, int w, int h,
                    double terrainMaxHeight, const HorizonOptions& options = {},
                    const FarFieldSource* far = nullptr, Executor* executor = nullptr);
TilePlan choosePlan(const TilePilot& pilot, double toleranceDeg);
// The smallest tolerance a plan meets for this pilot: its estimate at the most directions,
// with the margin (at least the method's floor, 0.025 degrees, with the margin).
double smallestTolerance(const TilePilot& pilot);

// The estimate for D directions given the pilot's e16 (exposed for tests).
double estimatedError(double e16Deg, int directions);
// The fewest of kPlanDirections whose estimate, with the margin, meets the tolerance (the
// most there is if none does): the count for exact horizons, as a whole-level sweep gives.
int directionsFor(double e16Deg, double toleranceDeg);
// The smallest tolerance directionsFor meets with at most `directions` (the most there are
// by default): the estimate at that count, with the margin.
double smallestTolerance(double e16Deg, int directions = kPlanDirections.back());

}  // namespace terralux
