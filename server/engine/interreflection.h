// Approximate interreflection: light that reaches a texel after one bounce off the terrain it
// sees below its horizon (docs/design.md, "Interreflection").
#pragma once

#include <functional>
#include <span>
#include <vector>

#include "engine/color.h"
#include "engine/executor.h"
#include "engine/lighting_geometry.h"

namespace terralux {

enum class InterreflectionMode;

// Adds interreflected light to `irradiance`, which holds the direct (sun + sky) irradiance on
// entry and the total on return. Voids neither receive nor contribute. `scratch` is working
// memory, grown as needed and kept by the caller between calls.
void addInterreflection(const LightingGeometry& geometry, InterreflectionMode mode, int radius,
                        const Rgb& albedo, std::span<Rgb> irradiance, std::vector<float>& scratch,
                        Executor& executor);

// The local form on texels [i0, i1): E / (1 - rho (1 - SVF)), voids left as they are.
void applyLocalInterreflection(const LightingGeometry& geometry, const Rgb& albedo,
                               std::span<Rgb> irradiance, std::size_t i0, std::size_t i1);

// Writes the direct irradiance of row y (all its texels, NaN on voids) into out[0, width).
using DirectRow = std::function<void(int y, Rgb* out)>;

// Direct light and neighbourhood interreflection in one pass: bands of rows compute their
// direct light (and that of `radius` rows either side, which the window reaches), sum the
// window while those rows are in cache and write each texel once. Equals the direct light
// followed by addInterreflection(kNeighbourhood) but for float rounding (relight_test.cpp).
// `scratch` is working memory kept by the caller (a ring of window rows per band).
void lightWithNeighbourhood(const LightingGeometry& geometry, int radius, const Rgb& albedo,
                            const DirectRow& direct, std::span<Rgb> irradiance,
                            std::vector<float>& scratch, Executor& executor);

// An upper bound on the relative RMS change (per channel, the largest) that
// addInterreflection would make to `irradiance` (the direct irradiance): with s the largest
// fraction of a texel's view that is terrain (1 - SVF) and rho the albedo,
//   neighbourhood: rho s max(E) / rms(E)   (a texel gains rho s_i times a window mean <= max E)
//   local:         rho s                    (E / (1 - rho s_i) - E <= rho s_i times the result)
// and the result's RMS is at least the direct one's. 0 for kNone or where nothing is lit.
// `over` (empty: all): the texels whose change is bounded (s and rms over them; max E over
// all, since their window means reach beyond them).
double interreflectionBound(const LightingGeometry& geometry, InterreflectionMode mode,
                            const Rgb& albedo, std::span<const Rgb> irradiance,
                            const SampleRect& over, Executor& executor);

}  // namespace terralux
