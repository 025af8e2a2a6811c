// Horizons labelled with TRUE azimuths on a projected grid. The grid's north is off true north
// by the meridian convergence gamma (the bearing of grid north clockwise from true north), so
// a direction of true azimuth A runs at grid azimuth A - gamma; gamma varies across the raster
// (up to about 3 degrees near a UTM zone edge, the longitude itself on a polar stereographic
// grid). The sweep runs along straight grid lines, so it is run at a few grid offsets and each
// texel takes its own true azimuths from them: a post-step outside every method.
#pragma once

#include <vector>

#include "engine/horizon.h"

namespace terralux {

// gamma (radians) sampled every `step` texels (and on the last column and row), bilinear in
// between: convergence varies smoothly, by under a microradian between lattice points of 32
// texels on any conformal projection of a DEM.
class ConvergenceMap {
 public:
  ConvergenceMap() = default;
  // samples: rows x cols lattice values, row-major; cols = (width - 2) / step + 2 (1 for width
  // 1), the same for rows. Throws InvalidInput for a wrong count or a non-finite value.
  ConvergenceMap(int width, int height, int step, std::vector<double> samples);
  static ConvergenceMap constant(int width, int height, double gamma);
  // Lattice points along a side of n texels (0, step, 2 step, ..., and n - 1).
  static int latticeSize(int n, int step) { return n <= 1 ? 1 : (n - 2) / step + 2; }
  static int latticePosition(int i, int n, int step) { return std::min(i * step, n - 1); }

  int width() const { return width_; }
  int height() const { return height_; }
  double at(int col, int row) const;  // radians
  double min() const;
  double max() const;

 private:
  int width_ = 1, height_ = 1, step_ = 1, cols_ = 1, rows_ = 1;
  std::vector<double> samples_ = {0.0};
};

// Horizons of `field` whose direction k is for true azimuth k * 2 pi / D at every texel (the
// field's azimuth(k) says so). Where gamma's range over the raster is at most 2 tolerance
// (radians), one run at grid offset -(mid gamma): each texel's bands are for its own true
// azimuths within `tolerance`. Otherwise runs at grid offsets -gamma_j, gamma_j equally spaced
// at most 2 tolerance apart over the range, and each texel blends linearly the two runs that
// bracket its own gamma: its value lies between horizons computed at most 2 tolerance either
// side of its true azimuth, nearer the nearer. Costs 1 + ceil(range / (2 tolerance)) runs of
// `method`, holding one run at a time beside the result. options.azimuth_offset is ignored.
HorizonField trueAzimuthHorizons(const HorizonMethod& method, const Heightfield& field,
                                 HorizonOptions options, const ConvergenceMap& gamma,
                                 double tolerance, Executor& executor);

// How many runs trueAzimuthHorizons makes for this map and tolerance.
int trueAzimuthRuns(const ConvergenceMap& gamma, double tolerance);

}  // namespace terralux
