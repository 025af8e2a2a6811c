// Small numeric helpers shared by the engine: vectors, angles, a fast atan with a stated bound.
#pragma once

#include <algorithm>
#include <cmath>
#include <numbers>

namespace terralux {

// An AVX2 copy of a hot loop next to the portable one, picked at load time (GCC; clang 14
// cannot link target_clones on member functions, so clang builds get the portable one).
#if defined(__GNUC__) && !defined(__clang__)
#define TERRALUX_AVX2_CLONES __attribute__((target_clones("avx2", "default")))
#define TERRALUX_AVX512_CLONES __attribute__((target_clones("avx512f", "avx2", "default")))
#else
#define TERRALUX_AVX512_CLONES
#define TERRALUX_AVX2_CLONES
#endif

inline constexpr double kPi = std::numbers::pi;
inline constexpr double kHalfPi = std::numbers::pi / 2;

constexpr double radians(double degrees) { return degrees * (kPi / 180.0); }
constexpr double degrees(double radians) { return radians * (180.0 / kPi); }

struct Vec3 {
  float x = 0, y = 0, z = 0;
};

inline float dot(const Vec3& a, const Vec3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }

inline Vec3 normalize(const Vec3& v) {
  const float len = std::sqrt(dot(v, v));
  return {v.x / len, v.y / len, v.z / len};
}

// Unit vector of azimuth phi (clockwise from north) and elevation e, both radians, in the
// local frame x east, y north, z up.
inline Vec3 directionFromAngles(double azimuth, double elevation) {
  const double c = std::cos(elevation);
  return {static_cast<float>(std::sin(azimuth) * c), static_cast<float>(std::cos(azimuth) * c),
          static_cast<float>(std::sin(elevation))};
}

// asin with its argument clamped to [-1, 1], so rounding never yields NaN.
inline double safeAsin(double x) { return std::asin(std::clamp(x, -1.0, 1.0)); }

// atan(x) for any x (infinities give +-pi/2), absolute error below 1.2e-5 rad (0.0007 deg);
// checked in math_test.cpp. Polynomial from Abramowitz and Stegun 4.4.49 after reducing the
// argument to [-1, 1]; branch-free so loops over it vectorise.
inline float fastAtan(float x) {
  const float ax = std::fabs(x);
  const bool big = ax > 1.0f;
  const float t = big ? 1.0f / ax : ax;
  const float t2 = t * t;
  float p = 0.0208351f;
  p = p * t2 - 0.0851330f;
  p = p * t2 + 0.1801410f;
  p = p * t2 - 0.3302995f;
  p = p * t2 + 0.9998660f;
  float r = p * t;
  r = big ? static_cast<float>(kHalfPi) - r : r;
  return std::copysign(r, x);
}

}  // namespace terralux
