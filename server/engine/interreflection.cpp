#include "engine/interreflection.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <mutex>
#include <vector>

#include "engine/lightmap.h"

namespace terralux {

void applyLocalInterreflection(const LightingGeometry& g, const Rgb& albedo, std::span<Rgb> e,
                               std::size_t i0, std::size_t i1) {
  for (std::size_t i = i0; i < i1; ++i) {
    if (g.voids[i]) continue;
    const float seen = 1.0f - g.svf[i];  // fraction of the view that is terrain
    for (int c = 0; c < 3; ++c) e[i][c] /= 1.0f - albedo[c] * seen;
  }
}

void addInterreflection(const LightingGeometry& g, InterreflectionMode mode, int radius,
                        const Rgb& albedo, std::span<Rgb> e, std::vector<float>& scratch,
                        Executor& executor) {
  if (mode == InterreflectionMode::kNone) return;
  const std::size_t n = g.texels();
  if (mode == InterreflectionMode::kLocal) {
    executor.parallelFor(n, [&](std::size_t i0, std::size_t i1) {
      applyLocalInterreflection(g, albedo, e, i0, i1);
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

double interreflectionBound(const LightingGeometry& g, InterreflectionMode mode,
                            const Rgb& albedo, std::span<const Rgb> e, const SampleRect& over,
                            Executor& executor) {
  if (mode == InterreflectionMode::kNone) return 0;
  const SampleRect in = over.empty() ? SampleRect{0, 0, g.width, g.height} : over;
  // Over valid texels: the largest E per channel; over those in `in`, the largest 1 - SVF and
  // per channel the sum of E^2.
  struct Stats {
    float seen = 0;
    std::array<double, 3> max{0, 0, 0}, squares{0, 0, 0};
    std::size_t count = 0;
  } all;
  std::mutex mutex;
  executor.parallelFor(static_cast<std::size_t>(g.height), [&](std::size_t r0, std::size_t r1) {
    Stats part;
    for (std::size_t r = r0; r < r1; ++r) {
      const bool rowIn = static_cast<int>(r) >= in.y0 && static_cast<int>(r) < in.y1;
      for (int x = 0; x < g.width; ++x) {
        const std::size_t i = r * g.width + x;
        if (g.voids[i]) continue;
        for (int c = 0; c < 3; ++c) part.max[c] = std::max<double>(part.max[c], e[i][c]);
        if (!rowIn || x < in.x0 || x >= in.x1) continue;
        part.seen = std::max(part.seen, 1.0f - g.svf[i]);
        for (int c = 0; c < 3; ++c) part.squares[c] += static_cast<double>(e[i][c]) * e[i][c];
        ++part.count;
      }
    }
    std::lock_guard lock(mutex);
    all.seen = std::max(all.seen, part.seen);
    for (int c = 0; c < 3; ++c) {
      all.max[c] = std::max(all.max[c], part.max[c]);
      all.squares[c] += part.squares[c];
    }
    all.count += part.count;
  });
  double bound = 0;
  for (int c = 0; c < 3; ++c) {
    const double rms = all.count ? std::sqrt(all.squares[c] / all.count) : 0.0;
    if (!(rms > 0)) continue;  // nothing lit in this channel: nothing to reflect
    const double gain = mode == InterreflectionMode::kLocal ? 1.0 : all.max[c] / rms;
    bound = std::max(bound, albedo[c] * all.seen * gain);
  }
  return bound;
}

}  // namespace terralux
