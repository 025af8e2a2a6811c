#include "engine/terrain_generator.h"

#include <array>
#include <cmath>
#include <limits>
#include <vector>

namespace terralux {

namespace {

std::uint32_t hash(std::int32_t x, std::int32_t y, std::uint32_t seed) {
  std::uint32_t h = seed * 0x9E3779B9u;
  h ^= static_cast<std::uint32_t>(x) * 0x85EBCA6Bu;
  h = (h ^ (h >> 13)) * 0xC2B2AE35u;
  h ^= static_cast<std::uint32_t>(y) * 0x27D4EB2Fu;
  h = (h ^ (h >> 15)) * 0x165667B1u;
  return h ^ (h >> 16);
}

// Gradient noise in [-1, 1] (Perlin's, with gradients from a hash).
double gradientNoise(double x, double y, std::uint32_t seed) {
  const double fx = std::floor(x), fy = std::floor(y);
  const auto ix = static_cast<std::int32_t>(fx), iy = static_cast<std::int32_t>(fy);
  const double tx = x - fx, ty = y - fy;
  // 32 unit gradients, picked by hash: as isotropic as random angles, without sin and cos.
  static const auto kGradients = [] {
    std::array<std::array<double, 2>, 32> g;
    for (int i = 0; i < 32; ++i) g[i] = {std::cos(2 * kPi * (i + 0.5) / 32), std::sin(2 * kPi * (i + 0.5) / 32)};
    return g;
  }();
  auto grad = [&](std::int32_t cx, std::int32_t cy, double dx, double dy) {
    const auto& g = kGradients[hash(cx, cy, seed) >> 27];
    return g[0] * dx + g[1] * dy;
  };
  auto fade = [](double t) { return t * t * t * (t * (t * 6 - 15) + 10); };
  const double n00 = grad(ix, iy, tx, ty), n10 = grad(ix + 1, iy, tx - 1, ty);
  const double n01 = grad(ix, iy + 1, tx, ty - 1), n11 = grad(ix + 1, iy + 1, tx - 1, ty - 1);
  const double u = fade(tx), v = fade(ty);
  const double a = n00 + u * (n10 - n00), b = n01 + u * (n11 - n01);
  return std::clamp((a + v * (b - a)) * 1.41421356, -1.0, 1.0);
}

double fbm(double x, double y, int octaves, std::uint32_t seed) {
  double sum = 0, amp = 0.5, freq = 1;
  for (int o = 0; o < octaves; ++o) {
    sum += amp * gradientNoise(x * freq, y * freq, seed + 101u * o);
    amp *= 0.5;
    freq *= 2.03;
  }
  return sum;
}

// Musgrave's ridged multifractal: sharp crests where the noise crosses zero, each octave
// weighted by the one before so that detail gathers on the ridges.
double ridged(double x, double y, int octaves, std::uint32_t seed) {
  double sum = 0, weight = 1, amp = 1, freq = 1, norm = 0;
  for (int o = 0; o < octaves; ++o) {
    double signal = 1.0 - std::fabs(gradientNoise(x * freq, y * freq, seed + 7919u * o));
    signal *= signal;
    signal *= weight;
    weight = std::clamp(signal * 2.0, 0.0, 1.0);
    sum += signal * amp;
    norm += amp;
    amp *= 0.45;
    freq *= 2.0;
  }
  return sum / norm;
}

}  // namespace

Heightfield generateTerrain(const TerrainSpec& s) {
  Heightfield field(s.width, s.height, s.cell_size, s.cell_size);
  if (!(s.relief > 0 && s.feature_size > 0))
    throw InvalidInput("terrain: relief and feature size must be > 0");
  // Octaves down to about four cells: finer detail would only alias.
  const int octaves = std::clamp(
      static_cast<int>(std::log2(s.feature_size / (4 * s.cell_size))) + 1, 1, 12);
  std::vector<double> raw(field.size());
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (int r = 0; r < s.height; ++r)
    for (int c = 0; c < s.width; ++c) {
      const double x = c * s.cell_size / s.feature_size, y = r * s.cell_size / s.feature_size;
      // Domain warp bends the ridges so that they do not follow the noise lattice.
      const double wx = x + 0.12 * fbm(x + 5.2, y + 1.3, 4, s.seed + 11u);
      const double wy = y + 0.12 * fbm(x - 3.7, y + 8.1, 4, s.seed + 23u);
      const double mountains = ridged(wx, wy, octaves, s.seed);
      const double base = 0.5 + 0.5 * fbm(x * 0.35, y * 0.35, 3, s.seed + 31u);
      const double v = std::pow(mountains, 1.6) * (0.55 + 0.45 * base);  // broad valleys
      raw[field.index(c, r)] = v;
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
  const double scale = hi > lo ? s.relief / (hi - lo) : 0.0;
  for (std::size_t i = 0; i < raw.size(); ++i)
    field.heights()[i] = static_cast<float>((raw[i] - lo) * scale);
  return field;
}

}  // namespace terralux
