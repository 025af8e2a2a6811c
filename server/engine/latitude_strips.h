// Horizons of a geographic grid (rows of equal latitude steps) with each row's own metric cell
// size: east-west cells shrink with cos(latitude), by a third between 40 and 60 degrees north,
// while a Heightfield has one dx. The method runs on the whole field at the cell sizes of a
// few knot rows, and each row between two knots blends those two runs linearly by its place
// between them: each texel's horizons are those of a regular grid of its own row's cell size
// (the same local-metric view a windowed tile takes of its window), to within the change of
// the horizons over a cell-size step of the tolerance, in second order.
#pragma once

#include <span>
#include <vector>

#include "engine/horizon.h"

namespace terralux {

// Knot rows, from 0 to the last row, each as far from the one before as the rows' dx and dy
// (metres, > 0, one per row) allow while staying within ratio (1 + tolerance)^2 of each other
// between the two knots; tolerance > 0 is relative.
std::vector<int> latitudeKnots(std::span<const double> rowDx, std::span<const double> rowDy,
                               double tolerance);

// Horizons of `field` with row r at cell size (rowDx[r], rowDy[r]); field.dx(), dy() unused.
// One run of `method` per knot, holding one run at a time beside the result.
HorizonField latitudeTrueHorizons(const HorizonMethod& method, const Heightfield& field,
                                  std::span<const double> rowDx, std::span<const double> rowDy,
                                  const HorizonOptions& options, double tolerance,
                                  Executor& executor);

}  // namespace terralux
