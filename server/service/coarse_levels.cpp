#include "service/coarse_levels.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "engine/far_field.h"

namespace terralux::service {

Heightfield joinWrapped(int x0, int w, int width,
                        const std::function<Heightfield(int x, int n)>& read) {
  if (x0 >= 0 && x0 + w <= width) return read(x0, w);
  std::vector<Heightfield> parts;
  for (int c = 0; c < w;) {
    const int x = ((x0 + c) % width + width) % width, n = std::min(w - c, width - x);
    parts.push_back(read(x, n));
    c += n;
  }
  const int h = parts.front().height();
  std::vector<float> heights(static_cast<std::size_t>(w) * h);
  std::vector<std::pair<int, int>> voids;
  for (int c0 = 0; const Heightfield& p : parts) {
    for (int r = 0; r < h; ++r)
      for (int c = 0; c < p.width(); ++c) {
        heights[static_cast<std::size_t>(r) * w + c0 + c] = p.at(c, r);  // voids filled
        if (p.isVoid(c, r)) voids.emplace_back(c0 + c, r);
      }
    c0 += p.width();
  }
  Heightfield out(w, h, parts.front().dx(), parts.front().dy(), std::move(heights));
  for (const auto& [c, r] : voids) out.setVoid(c, r);
  return out;
}

Heightfield readLevelWindow(const geo::RasterSource& raster, int level, const Window& w,
                            std::pair<double, double>* range, bool wraps) {
  const int f = 1 << level;
  const int by0 = std::max(0, (w.y0 - 1) * f);
  const int by1 = std::min(raster.height() - 1, (w.y0 + w.h) * f);
  const int bx0 = wraps ? (w.x0 - 1) * f : std::max(0, (w.x0 - 1) * f);
  const int bx1 = wraps ? (w.x0 + w.w) * f : std::min(raster.width() - 1, (w.x0 + w.w) * f);
  Heightfield field = joinWrapped(bx0, bx1 - bx0 + 1, raster.width(), [&](int x, int n) {
    return raster.read(x, by0, n, by1 - by0 + 1);
  });
  if (range)
    for (std::size_t i = 0; i < field.size(); ++i)
      if (!field.voidMask()[i]) {
        range->first = std::min<double>(range->first, field.heights()[i]);
        range->second = std::max<double>(range->second, field.heights()[i]);
      }
  for (int l = 0; l < level; ++l) field = halveResolution(field);
  // bx0 is a multiple of f, so bx0 / f is exact even where it is negative.
  return field.crop(w.x0 - bx0 / f, w.y0 - by0 / f, w.w, w.h);
}

Heightfield readClipmapWindow(const geo::RasterSource& raster, int level, const Window& w,
                              std::int64_t maxBaseCells, bool wraps) {
  const std::int64_t f = std::int64_t{1} << level;
  // The base samples readLevelWindow reads: its margin of a level sample, clipped to the
  // raster (but for the columns of one that wraps).
  const auto extent = [f](std::int64_t x0, std::int64_t n, std::int64_t size, bool open) {
    const std::int64_t a = (x0 - 1) * f, b = (x0 + n) * f;
    return open ? b - a + 1 : std::min(size - 1, b) - std::max<std::int64_t>(0, a) + 1;
  };
  if (level == 0 || extent(w.x0, w.w, raster.width(), wraps) *
                            extent(w.y0, w.h, raster.height(), false) <=
                        maxBaseCells)
    return readLevelWindow(raster, level, w, nullptr, wraps);
  const int width = static_cast<int>((raster.width() + f - 1) / f);
  return joinWrapped(w.x0, w.w, width, [&](int x, int n) {
    return raster.readSampled(1 << level, x, w.y0, n, w.h);
  });
}

const char* describe(CoarseSource source) {
  switch (source) {
    case CoarseSource::kHalved: return "halved from every base sample";
    case CoarseSource::kOverview: return "from the raster's overview";
    case CoarseSource::kSampled: return "sampled, one base sample in 2^L";
  }
  return "?";
}

namespace {

// Every base sample, in blocks, so that no more than a block's base samples are read at once.
CoarseLevel halvedLevel(const geo::RasterSource& raster, int level, int width, int height,
                        double dx, double dy) {
  std::vector<float> heights(static_cast<std::size_t>(width) * height);
  std::vector<std::uint8_t> voids(heights.size());
  CoarseLevel out;
  out.range = {INFINITY, -INFINITY};
  const int block = std::max(16, 4096 >> level);
  for (int y0 = 0; y0 < height; y0 += block)
    for (int x0 = 0; x0 < width; x0 += block) {
      const Window w{x0, y0, std::min(block, width - x0), std::min(block, height - y0)};
      const Heightfield part = readLevelWindow(raster, level, w, &out.range);
      for (int r = 0; r < w.h; ++r)
        for (int c = 0; c < w.w; ++c) {
          const std::size_t i = static_cast<std::size_t>(y0 + r) * width + x0 + c;
          heights[i] = part.at(c, r);
          voids[i] = part.isVoid(c, r);
        }
    }
  out.field = Heightfield(width, height, dx, dy, std::move(heights));
  for (std::size_t i = 0; i < voids.size(); ++i)
    if (voids[i]) out.field.setVoid(static_cast<int>(i % width), static_cast<int>(i / width));
  return out;
}

}  // namespace

CoarseLevel readCoarseLevel(const geo::RasterSource& raster, int level, int width, int height,
                            double dx, double dy, std::int64_t wholeReadCells) {
  if (std::int64_t{raster.width()} * raster.height() <= wholeReadCells)
    return halvedLevel(raster, level, width, height, dx, dy);
  bool overview = false;
  Heightfield sampled = raster.readSampled(1 << level, &overview);
  CoarseLevel out;
  out.source = overview ? CoarseSource::kOverview : CoarseSource::kSampled;
  out.range = {INFINITY, -INFINITY};
  for (std::size_t i = 0; i < sampled.size(); ++i)
    if (!sampled.voidMask()[i]) {
      out.range.first = std::min<double>(out.range.first, sampled.heights()[i]);
      out.range.second = std::max<double>(out.range.second, sampled.heights()[i]);
    }
  // Its cell size is the raster's times 2^L, as the pyramid's levels are.
  if (sampled.width() != width || sampled.height() != height)
    throw geo::RasterError(raster.path() + ": sampled level of the wrong size");
  out.field = std::move(sampled);
  return out;
}

}  // namespace terralux::service
