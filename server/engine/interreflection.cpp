#include "engine/interreflection.h"

#include <vector>

#include "engine/lightmap.h"

namespace terralux {

namespace {
// Summed-area table of direct irradiance and of the count of valid texels, (w+1) x (h+1).
struct SummedArea {
  int w, h;
  std::vector<double> sum[3];
  std::vector<double> count;
  double at(const std::vector<double>& t, int c, int r) const {
    return t[static_cast<std::size_t>(r) * (w + 1) + c];
  }
  double box(const std::vector<double>& t, int c0, int r0, int c1, int r1) const {
    return at(t, c1, r1) - at(t, c0, r1) - at(t, c1, r0) + at(t, c0, r0);
  }
};
}  // namespace

void addInterreflection(const LightingGeometry& g, InterreflectionMode mode, int radius,
                        const Rgb& albedo, std::span<Rgb> e, Executor& executor) {
  if (mode == InterreflectionMode::kNone) return;
  const std::size_t n = g.texels();
  if (mode == InterreflectionMode::kLocal) {
    executor.parallelFor(n, [&](std::size_t i0, std::size_t i1) {
      for (std::size_t i = i0; i < i1; ++i) {
        if (g.voids[i]) continue;
        const float seen = 1.0f - g.svf[i];  // fraction of the view that is terrain
        for (int c = 0; c < 3; ++c) e[i][c] /= 1.0f - albedo[c] * seen;
      }
    });
    return;
  }
  const int w = g.width, h = g.height;
  SummedArea sat{w, h, {}, {}};
  const std::size_t size = static_cast<std::size_t>(w + 1) * (h + 1);
  for (auto& s : sat.sum) s.assign(size, 0.0);
  sat.count.assign(size, 0.0);
  for (int r = 0; r < h; ++r) {
    double row[3] = {0, 0, 0}, rowCount = 0;
    for (int c = 0; c < w; ++c) {
      const std::size_t i = static_cast<std::size_t>(r) * w + c;
      if (!g.voids[i]) {
        for (int ch = 0; ch < 3; ++ch) row[ch] += e[i][ch];
        rowCount += 1;
      }
      const std::size_t o = static_cast<std::size_t>(r + 1) * (w + 1) + (c + 1);
      const std::size_t up = static_cast<std::size_t>(r) * (w + 1) + (c + 1);
      for (int ch = 0; ch < 3; ++ch) sat.sum[ch][o] = sat.sum[ch][up] + row[ch];
      sat.count[o] = sat.count[up] + rowCount;
    }
  }
  executor.parallelFor(static_cast<std::size_t>(h), [&](std::size_t r0, std::size_t r1) {
    for (std::size_t rr = r0; rr < r1; ++rr) {
      const int r = static_cast<int>(rr);
      const int ra = std::max(r - radius, 0), rb = std::min(r + radius + 1, h);
      for (int c = 0; c < w; ++c) {
        const std::size_t i = static_cast<std::size_t>(r) * w + c;
        if (g.voids[i]) continue;
        const int ca = std::max(c - radius, 0), cb = std::min(c + radius + 1, w);
        const double count = sat.box(sat.count, ca, ra, cb, rb);
        const float seen = 1.0f - g.svf[i];
        for (int ch = 0; ch < 3; ++ch) {
          const double mean = sat.box(sat.sum[ch], ca, ra, cb, rb) / count;
          e[i][ch] += static_cast<float>(albedo[ch] * mean * seen);
        }
      }
    }
  });
}

}  // namespace terralux
