// Approximate interreflection: light that reaches a texel after one bounce off the terrain it
// sees below its horizon (DESIGN.md, "Interreflection").
#pragma once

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

}  // namespace terralux
