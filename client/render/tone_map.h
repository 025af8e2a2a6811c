// Tone mapping of linear lightmaps and the sRGB curve, the same on the CPU (fixed-function
// path, tests) as in the shader (renderer.cpp keeps the GLSL twin of these lines).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace terralux::render {

// Exposure times irradiance to display-linear [0, 1): 1 - exp(-x), so that a lightmap's
// HDR range rolls off smoothly instead of clipping.
inline float toneMap(float linear, float exposure) {
  return 1.0f - std::exp(-std::max(linear, 0.0f) * exposure);
}

inline float srgbEncode(float v) {
  v = std::clamp(v, 0.0f, 1.0f);
  return v <= 0.0031308f ? 12.92f * v : 1.055f * std::pow(v, 1 / 2.4f) - 0.055f;
}

inline float srgbDecode(float v) {
  return v <= 0.04045f ? v / 12.92f : std::pow((v + 0.055f) / 1.055f, 2.4f);
}

inline std::uint8_t toByte(float v) {
  return static_cast<std::uint8_t>(std::lround(std::clamp(v, 0.0f, 1.0f) * 255.0f));
}

}  // namespace terralux::render
