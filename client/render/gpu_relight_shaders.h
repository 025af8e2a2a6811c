// The GLSL sources of the GPU relight (gpu_relight.cpp compiles and links them): a
// full-screen triangle (kFullScreen), sun and sky per texel (kDirect), the interreflection
// box's row sums (kRows) and the interreflection form on the direct light (kFinal).
#pragma once

namespace terralux::render::relight_shaders {

extern const char* const kFullScreen;
extern const char* const kDirect;
extern const char* const kRows;
extern const char* const kFinal;

// The most directions kDirect takes: the size of its sinAzimuth and cosAzimuth tables.
inline constexpr int kMaxDirections = 64;

}  // namespace terralux::render::relight_shaders
