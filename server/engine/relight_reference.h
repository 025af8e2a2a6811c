// The relight as it was before the one-pass fast path: sun and sky per texel with
// SkySectorTable's weighted sums, then interreflection in passes of its own. Kept as the
// ground truth that relight() is tested against (relight_test.cpp); not for production use.
#pragma once

#include "engine/lightmap.h"

namespace terralux {

void relightReference(const LightingGeometry& geometry, const LightingParams& params,
                      Executor& executor, Lightmap& out);

// Interreflection in passes of its own over out.irradiance (the direct light on entry), with
// the tolerance's bound and skip: the reference's, and relight's when a tolerance is given.
void addInterreflectionPasses(const LightingGeometry& geometry, const LightingParams& params,
                              Executor& executor, Lightmap& out);

}  // namespace terralux
