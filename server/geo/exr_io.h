// HDR lightmaps as OpenEXR images.
#pragma once

#include <span>
#include <string>

#include "engine/color.h"

namespace terralux::geo {

enum class ExrPixel { kHalf, kFloat };

// Linear RGB, width * height values, row 0 at the top (north). NaN (voids) is kept as NaN,
// which EXR readers treat as missing. Written to a temporary name and renamed.
void writeExr(const std::string& path, int width, int height, std::span<const Rgb> pixels,
              ExrPixel type);

}  // namespace terralux::geo
