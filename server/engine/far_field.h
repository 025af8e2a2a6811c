// The far field: horizons cast by distant terrain, read from coarse copies of it (a height
// pyramid), so that a tile's cost grows with the log of the search distance, not the distance.
// The near field (a window around the tile, at full resolution) comes from any horizon
// method; addFarField raises those horizons to what lies beyond the window.
#pragma once

#include <span>
#include <vector>

#include "engine/executor.h"
#include "engine/heightfield.h"
#include "engine/horizon.h"

namespace terralux {

// Coarse copies of one terrain. Sample j of a level with factor f lies on base sample j * f;
// level cell sizes are the base's times f. A level may be a window of its level: its sample
// (0, 0) is level sample (col0, row0). Finer levels may cover less ground than coarser ones
// (a clipmap): a ray that leaves a level's window goes on in the next coarser level.
// A level that closes east-west (a global raster's, of whole base cells) has `wrap` level
// samples a turn: its column c is column c + wrap; a window of it may run past either side.
struct HeightLevel {
  const Heightfield* field;
  int factor;
  int col0 = 0, row0 = 0;
  int wrap = 0;  // 0: the level ends at its first and last columns
};

// How far-field rays cross the base grid. Without one (FarFieldOptions::paths null) a ray runs
// straight in the grid at the window's cell size: on a geographic grid a straight line in
// (longitude, latitude), which leaves the great circle of its start azimuth by about
// d^2 |sin azimuth| tan(latitude) / 2R (docs/accuracy-and-speed.md, "Geodesic far field").
class FarRayPaths {
 public:
  virtual ~FarRayPaths() = default;
  // Base-sample offsets (dcol, drow) from a ray's start on base row `row` along `azimuth`
  // (radians clockwise from north), at each of `distances` (metres along the ray,
  // increasing): the same for every column of a row; NaN where the ray has no sample but
  // goes on (over a pole, between the polar rows). Thread-safe.
  virtual void offsets(double row, double azimuth, std::span<const double> distances,
                       std::span<double> dcol, std::span<double> drow) const = 0;
  // Metres after which a ray comes back to where it started (round the globe), or infinity.
  virtual double turn() const = 0;
};

struct FarFieldOptions {
  // Metres: terrain nearer than this is the near field's; the far field starts here.
  double near_distance = 0;
  // Samples per doubling of distance: a sample every distance / steps_per_octave metres,
  // from the finest level whose cell is no larger than that step.
  int steps_per_octave = 32;
  // Far horizons are computed every `spacing` window samples (and on the last row and
  // column) and interpolated between them, corrected for each sample's own height. 0: an
  // eighth of near_distance in samples, in [2, 16]: the far horizon turns at a rate that
  // falls with distance, so the spacing may grow with it (tests/stability: a mountain just
  // beyond a 32-sample apron is 0.69 degrees mean off at spacing 8, 0.24 at 4).
  int spacing = 0;
  // Where rays run (not owned; null: straight in the grid). Geographic rasters pass
  // geo::GeodesicRays, so that rays follow geodesics and distances are geodesic.
  const FarRayPaths* paths = nullptr;
};

// Window sample (c, r) lies on base sample (base_col + c * window_factor,
// base_row + r * window_factor). `levels` is finest first, factors relative to the base grid;
// the window's cell size must be the base's times window_factor. Horizons of voids stay NaN.
// Searches to options.max_distance (horizon options: curvature and refraction as there).
void addFarField(HorizonField& horizons, const Heightfield& window, int base_col, int base_row,
                 int window_factor, const std::vector<HeightLevel>& levels,
                 const FarFieldOptions& far, const HorizonOptions& options, Executor& executor);

// The far horizon (radians; about -pi/2 where there is no far terrain) of one point at base
// sample (baseCol, baseRow) and `height`, along one azimuth: the steepest terrain beyond
// far.near_distance, as addFarField finds it for a window of windowFactor (base cells
// baseDx x baseDy).
double farHorizon(const std::vector<HeightLevel>& levels, double baseCol, double baseRow,
                  double height, double azimuth, double baseDx, double baseDy, int windowFactor,
                  const FarFieldOptions& far, const HorizonOptions& options);

// The coarse copies of a whole terrain held in memory: halveResolution repeatedly, down to
// about minSide samples, as far-field levels (factors 2, 4, 8, ...). The levels point into
// the pyramid, so it is neither copied nor moved.
struct HeightPyramid {
  explicit HeightPyramid(const Heightfield& base, int minSide = 8);
  HeightPyramid(const HeightPyramid&) = delete;
  HeightPyramid& operator=(const HeightPyramid&) = delete;
  std::vector<Heightfield> fields;
  std::vector<HeightLevel> levels;
};

// Level l + 1 of a height pyramid from level l: sample j on sample 2j, smoothed with
// (1, 2, 1) / 4 weights in each axis (renormalised at the edges); a void stays a void.
Heightfield halveResolution(const Heightfield& field);

// Horizons of the region [x0, x0 + w) x [y0, y0 + h) of `near` (a window of the terrain at
// level resolution whose sample (0, 0) is base sample (base_col, base_row)): `method` over
// the whole window, then addFarField beyond `far.near_distance`.
HorizonField nearAndFarHorizons(const HorizonMethod& method, const Heightfield& near, int x0,
                                int y0, int w, int h, int base_col, int base_row,
                                int window_factor, const std::vector<HeightLevel>& levels,
                                const FarFieldOptions& far, const HorizonOptions& options,
                                Executor& executor);

}  // namespace terralux
