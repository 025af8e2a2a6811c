// The speed-accuracy chart's terrains, ground truth and error statistics, shared by
// speed_accuracy (terralux's configurations) and peer_score (GRASS, SAGA and terralux-bake
// outputs read back from files), so that every row of docs/speed-accuracy.csv is scored
// against the same truth with the same statistics.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "engine/executor.h"
#include "engine/heightfield.h"
#include "engine/horizon.h"
#include "lightmap_score.h"

namespace terralux::bench {

inline constexpr int kTruthDirections = 128;
inline constexpr int kStride = 8;   // evaluation texels: every 8th in each axis ...
inline constexpr int kMargin = 16;  // ... this far from the border

// The chart's terrains, in its order: a 256 x 256 fractal (seed 21, 30 m), and the central
// 256 x 256 crop of bigtujunga_utm11_30m.tif when dem_dir is given and has it. A missing
// DEM fails in CI (returns false) and is left out elsewhere.
bool chartTerrains(const std::string& dem_dir,
                   std::vector<std::pair<std::string, Heightfield>>& terrains);

struct Truth {
  std::vector<Texel> points;
  std::vector<double> horizon;  // [point * 128 + k], radians, azimuth 2 pi k / 128
  std::vector<double> svf;      // Monte Carlo
  std::vector<std::vector<char>> sunVisible;    // per sun, per point
  std::vector<std::vector<double>> irradiance;  // per sun, per point (W/m^2, grey)
};

struct Sun {
  double azimuth, elevation;  // radians
};
const std::vector<Sun>& chartSuns();  // 135 deg at 12 deg, 250 at 30, 80 at 5
inline constexpr double kSkyRadiance = 30;  // uniform sky, W/m^2/sr

// `reference` at 128 azimuths and full distance, no curvature, for horizons; a Monte Carlo
// ray tracer over the bilinear heightfield (1024 stratified cosine-weighted rays about the
// Horn normal, the sky above the horizontal) for the sky view factor and the suns.
Truth groundTruth(const Heightfield& f, Executor& pool);

// Does the ray from just above sample (col, row) along unit direction (dx, dy, dz) (x east,
// y north, z up) hit the terrain? Half-cell steps over bilinear heights to the edge.
bool occluded(const Heightfield& f, int col, int row, double dx, double dy, double dz);

double percentile(std::vector<double> v, double q);

struct ErrorStats {
  double mean = 0, p99 = 0;
};
// Horizon error (degrees): at each of the truth's 128 azimuths, the field's horizon
// interpolated between its own (equally spaced) directions, against the truth there: what a
// sun at any azimuth would see.
ErrorStats horizonError(const Heightfield& f, const Truth& truth, const HorizonField& horizons);
// |svf - truth| at the truth's points; svf has one value per texel of f.
ErrorStats svfError(const Heightfield& f, const Truth& truth, std::span<const float> svf);

}  // namespace terralux::bench
