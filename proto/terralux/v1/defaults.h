// What the API's zero values stand for where the proto documents a default, for the server
// and the clients alike (header-only, beside the proto: no client depends on server/ for it).
#pragma once

namespace terralux::v1 {

// LightingParameters.exposure 0: the multiplier of 8-bit sRGB tiles, and the viewer's
// default before its tone mapping.
inline constexpr double kDefaultExposure = 1.0 / 1500;

}  // namespace terralux::v1
