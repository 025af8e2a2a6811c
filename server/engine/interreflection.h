// Approximate interreflection: light that reaches a texel after one bounce off the terrain it
// sees below its horizon (DESIGN.md, "Interreflection").
#pragma once

#include <span>

#include "engine/color.h"
#include "engine/executor.h"
#include "engine/lighting_geometry.h"

namespace terralux {

enum class InterreflectionMode;

// Adds interreflected light to `irradiance`, which holds the direct (sun + sky) irradiance on
// entry and the total on return. Voids neither receive nor contribute.
void addInterreflection(const LightingGeometry& geometry, InterreflectionMode mode, int radius,
                        const Rgb& albedo, std::span<Rgb> irradiance, Executor& executor);

}  // namespace terralux
