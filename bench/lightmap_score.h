// The whole lightmap scored against the path tracer (tests/reference/path_tracer.h): the
// lighting states it is scored under, the traced truth at a set of texels, and a
// configuration's error per interreflection form. Used by speed_accuracy and
// lightmap_accuracy.
#pragma once

#include <string>
#include <vector>

#include "engine/heightfield.h"
#include "engine/horizon.h"
#include "engine/lighting_geometry.h"
#include "engine/lightmap.h"
#include "reference/path_tracer.h"

namespace terralux::bench {

struct Texel {
  int col, row;
};

// Every `stride`-th texel in each axis, `margin` texels away from the border, not void.
std::vector<Texel> evaluationTexels(const Heightfield& field, int stride, int margin);

struct LightingState {
  std::string name;
  LightingParams params;  // interreflection form left to the scoring
};
// The clear sky (Preetham, turbidity 3) with the sun at 135 deg / 12 deg, 250 / 30 and
// 80 / 5, and the CIE overcast sky without sun; the engine's default albedo 0.2.
std::vector<LightingState> scoredLightings();

struct LightmapTruth {
  std::vector<Texel> texels;
  std::vector<std::vector<Rgb>> irradiance;  // [state][texel], the mean of two traced runs
  // Relative RMS noise of that mean, from the difference of the two runs (independent
  // seeds): rms(T1 - T2) / (2 rms(T)), over every state, texel and channel.
  double noise = 0;
  double seconds = 0;
};
LightmapTruth traceTruth(const Heightfield& field, std::vector<Texel> texels,
                         const std::vector<LightingState>& states,
                         const reference::PathTracerOptions& options, Executor& executor);

struct LightmapError {
  double rms = 0;      // sqrt(sum (E - T)^2 / sum T^2) over states, texels and channels
  double p99 = 0;      // 99th percentile over states and texels of |E - T| / T (channel sums)
  double seconds = 0;  // one relight of the whole field (median of 3, all states' mean)
};
// The engine's lightmap from `geometry` under every state, with `form`, against the truth.
// `sunHorizons`: each state's horizon at its sun's own azimuth (LightingParams::sun_horizon),
// or empty: the sun's horizon interpolated between the geometry's directions.
LightmapError scoreLightmap(const LightingGeometry& geometry, const LightmapTruth& truth,
                            const std::vector<LightingState>& states, InterreflectionMode form,
                            Executor& executor,
                            const std::vector<std::vector<float>>& sunHorizons = {});

// Each state's horizon at its sun's azimuth, by `method` over `field` (as the geometry's
// horizons, `options` their options); `seconds` gets one plane's time (the states' mean).
std::vector<std::vector<float>> sunHorizons(const HorizonMethod& method, const Heightfield& field,
                                            const HorizonOptions& options,
                                            const std::vector<LightingState>& states,
                                            Executor& executor, double* seconds = nullptr);

}  // namespace terralux::bench
