#include "palette.h"

#include <algorithm>
#include <cmath>

namespace terralux::render {

namespace {

struct Rgb8 {
  double r, g, b;
};

Rgb8 mix(const Rgb8& a, const Rgb8& b, double t) {
  t = std::clamp(t, 0.0, 1.0);
  return {a.r + (b.r - a.r) * t, a.g + (b.g - a.g) * t, a.b + (b.b - a.b) * t};
}

double smoothstep(double e0, double e1, double x) {
  const double t = std::clamp((x - e0) / (e1 - e0), 0.0, 1.0);
  return t * t * (3 - 2 * t);
}

}  // namespace

std::vector<std::uint8_t> hypsometricColour(const TileData& t, double minHeight,
                                            double maxHeight) {
  const Rgb8 grass{96, 124, 62}, forest{70, 92, 52}, rock{128, 116, 104}, snow{236, 238, 242};
  std::vector<std::uint8_t> out(static_cast<std::size_t>(t.width) * t.height * 3);
  const double range = std::max(1.0, maxHeight - minHeight);
  auto h = [&](int c, int r) {
    c = std::clamp(c, 0, t.width - 1);
    r = std::clamp(r, 0, t.height - 1);
    const float v = t.heights[static_cast<std::size_t>(r) * t.width + c];
    return std::isfinite(v) ? static_cast<double>(v) : minHeight;
  };
  for (int r = 0; r < t.height; ++r)
    for (int c = 0; c < t.width; ++c) {
      const double gx = (h(c + 1, r) - h(c - 1, r)) / (2 * t.dx);
      const double gy = (h(c, r + 1) - h(c, r - 1)) / (2 * t.dy);
      const double slope = std::atan(std::hypot(gx, gy));  // radians
      const double e = (h(c, r) - minHeight) / range;      // 0 lowest, 1 highest
      Rgb8 col = mix(grass, forest, smoothstep(0.15, 0.45, e));
      col = mix(col, rock, smoothstep(0.45, 0.7, e));
      col = mix(col, rock, smoothstep(0.5, 0.8, slope));  // steeper than ~30-45 degrees
      col = mix(col, snow, smoothstep(0.72, 0.85, e) * (1 - smoothstep(0.6, 0.9, slope)));
      std::uint8_t* p = &out[(static_cast<std::size_t>(r) * t.width + c) * 3];
      p[0] = static_cast<std::uint8_t>(col.r);
      p[1] = static_cast<std::uint8_t>(col.g);
      p[2] = static_cast<std::uint8_t>(col.b);
    }
  return out;
}

std::vector<std::uint8_t> detailTexture(int size) {
  // Two octaves of hashed value noise on a periodic lattice, then centred on 128.
  auto hash = [](unsigned x, unsigned y) {
    unsigned h = x * 374761393u + y * 668265263u;
    h = (h ^ (h >> 13)) * 1274126177u;
    return ((h ^ (h >> 16)) & 0xffff) / 65535.0;
  };
  std::vector<double> v(static_cast<std::size_t>(size) * size);
  double mean = 0;
  for (int r = 0; r < size; ++r)
    for (int c = 0; c < size; ++c) {
      double sum = 0, amp = 1, norm = 0;
      for (int cells = 8; cells <= 32; cells *= 4) {
        const double x = static_cast<double>(c) * cells / size, y = static_cast<double>(r) * cells / size;
        const int x0 = static_cast<int>(x), y0 = static_cast<int>(y);
        const double fx = x - x0, fy = y - y0;
        auto n = [&](int a, int b) { return hash(a % cells, b % cells); };
        const double top = n(x0, y0) + (n(x0 + 1, y0) - n(x0, y0)) * fx;
        const double bottom = n(x0, y0 + 1) + (n(x0 + 1, y0 + 1) - n(x0, y0 + 1)) * fx;
        sum += amp * (top + (bottom - top) * fy);
        norm += amp;
        amp *= 0.5;
      }
      v[static_cast<std::size_t>(r) * size + c] = sum / norm;
      mean += sum / norm;
    }
  mean /= static_cast<double>(v.size());
  std::vector<std::uint8_t> out(v.size());
  for (std::size_t i = 0; i < v.size(); ++i)
    out[i] = static_cast<std::uint8_t>(std::clamp(128 + (v[i] - mean) * 160, 0.0, 255.0));
  return out;
}

}  // namespace terralux::render
