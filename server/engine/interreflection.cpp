#include "engine/interreflection.h"

#include <array>
#include <vector>

#include "engine/lightmap.h"

namespace terralux {

void addInterreflection(const LightingGeometry& g, InterreflectionMode mode, int radius,
                        const Rgb& albedo, std::span<Rgb> e, std::vector<float>& scratch,
                        Executor& executor) {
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
  // Neighbourhood: the mean direct irradiance over a (2 radius + 1)^2 window of valid texels,
  // as a separable box filter with running sums (double, so that long rows lose nothing).
  // Lanes: r, g, b, count of valid texels.
  const int w = g.width, h = g.height;
  scratch.resize(4 * n);  // row-window sums, 4 lanes per texel, kept between relights
  float* rows = scratch.data();
  executor.parallelFor(static_cast<std::size_t>(h), [&](std::size_t r0, std::size_t r1) {
    std::vector<std::array<double, 4>> prefix(static_cast<std::size_t>(w) + 1);
    for (std::size_t r = r0; r < r1; ++r) {
      prefix[0] = {0, 0, 0, 0};
      for (int c = 0; c < w; ++c) {
        const std::size_t i = r * w + c;
        auto next = prefix[c];
        if (!g.voids[i]) {
          for (int ch = 0; ch < 3; ++ch) next[ch] += e[i][ch];
          next[3] += 1;
        }
        prefix[c + 1] = next;
      }
      for (int c = 0; c < w; ++c) {
        const int ca = std::max(c - radius, 0), cb = std::min(c + radius + 1, w);
        for (int ch = 0; ch < 4; ++ch)
          rows[(r * w + c) * 4 + ch] = static_cast<float>(prefix[cb][ch] - prefix[ca][ch]);
      }
    }
  });
  // Columns in chunks: each thread keeps running sums for its columns, row by row.
  executor.parallelFor(static_cast<std::size_t>(w), [&](std::size_t c0, std::size_t c1) {
    const std::size_t span = c1 - c0;
    std::vector<std::array<double, 4>> sum(span, {0, 0, 0, 0});
    auto add = [&](int r, double sign) {
      for (std::size_t j = 0; j < span; ++j)
        for (int ch = 0; ch < 4; ++ch)
          sum[j][ch] += sign * rows[(static_cast<std::size_t>(r) * w + c0 + j) * 4 + ch];
    };
    for (int r = 0; r < std::min(radius, h); ++r) add(r, 1);
    for (int r = 0; r < h; ++r) {
      if (r + radius < h) add(r + radius, 1);
      if (r - radius - 1 >= 0) add(r - radius - 1, -1);
      for (std::size_t j = 0; j < span; ++j) {
        const std::size_t i = static_cast<std::size_t>(r) * w + c0 + j;
        if (g.voids[i]) continue;
        const float seen = 1.0f - g.svf[i];
        const double count = std::max(sum[j][3], 1.0);
        for (int ch = 0; ch < 3; ++ch)
          e[i][ch] += static_cast<float>(albedo[ch] * (sum[j][ch] / count) * seen);
      }
    }
  });
}

}  // namespace terralux
