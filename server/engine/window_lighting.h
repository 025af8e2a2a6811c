// Lighting one window of a geometry exactly as relight() lights it within the whole: what a
// server needs to light a tile of a level, and how far past the tile it must read.
#pragma once

#include "engine/lightmap.h"

namespace terralux {

// Texels of geometry past a window that lighting the window reads: the interreflection
// box's half-width under kNeighbourhood, else 0. A window whose geometry reaches this far
// past it (or to the geometry's edge) is lit as the whole geometry lights it.
int relightApron(const LightingParams& params);

// The window [x0, x1) x [y0, y1) of `geometry` lit as relight(geometry) lights those texels:
// relit with relightApron(params) around it, as far as the geometry reaches, with an
// interreflection tolerance bounded over the window's texels (params.interreflection_texels
// is set here). A lightmap of the window's size, on the calling thread.
Lightmap relightWindow(const LightingGeometry& geometry, const SampleRect& window,
                       const LightingParams& params);

}  // namespace terralux
