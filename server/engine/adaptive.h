// Adaptive quality: the cheapest horizon configuration for a tile that meets a requested
// horizon tolerance, chosen from a small pilot computation on the tile itself, with an
// estimate of the error that the choice leaves.
#pragma once

#include "engine/errors.h"
#include "engine/heightfield.h"
#include "engine/horizon.h"

namespace terralux {

struct TilePlan {
  bool horizons = true;   // false: flat, and nothing anywhere rises above it
  int directions = 16;    // of {4, 6, 8, 12, 16, 24, 32, 48, 64, 96, 128}
  double estimate_deg = 0;  // expected mean horizon error at any azimuth, degrees
};

// Plans the region [x0, x0 + w) x [y0, y0 + h) of `near` (its window with an apron).
// terrainMaxHeight: the highest point of the whole terrain (for the flat-tile test).
// The estimate: a pilot of reference rays at 32 directions on a sparse grid of the region
// gives the interpolation error of 16 directions, e16 (two thirds of the mean midpoint
// error); other counts scale as (16 / D)^1.22 (the slope of the sweep's front in
// docs/speed-accuracy.md), and the sweep's own per-direction error, 0.025 degrees, adds in
// quadrature. The plan takes the fewest directions whose estimate is below the tolerance
// divided by a margin of 1.8: the median estimate was 0.75 to 0.94 of the measured error,
// and 1.5 left 86 to 94 % of tiles within the tolerance (docs/speed-accuracy.md).
TilePlan planTile(const Heightfield& near, int x0, int y0, int w, int h, double toleranceDeg,
                  double terrainMaxHeight);

// The estimate for D directions given the pilot's e16 (exposed for tests).
double estimatedError(double e16Deg, int directions);

}  // namespace terralux
