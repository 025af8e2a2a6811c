#include "engine/heightfield.h"

#include <algorithm>
#include <cmath>

namespace terralux {

namespace {
void checkGrid(int width, int height, double dx, double dy) {
  if (width < 1 || height < 1)
    throw InvalidInput("heightfield: grid must be at least 1 x 1, got " + std::to_string(width) +
                       " x " + std::to_string(height));
  if (!(std::isfinite(dx) && dx > 0) || !(std::isfinite(dy) && dy > 0))
    throw InvalidInput("heightfield: cell size must be finite and > 0, got dx=" +
                       std::to_string(dx) + " dy=" + std::to_string(dy));
}
}  // namespace

Heightfield::Heightfield(int width, int height, double dx, double dy) {
  checkGrid(width, height, dx, dy);
  width_ = width;
  height_ = height;
  dx_ = dx;
  dy_ = dy;
  heights_.assign(static_cast<std::size_t>(width) * static_cast<std::size_t>(height), 0.0f);
  voids_.assign(heights_.size(), 0);
}

Heightfield::Heightfield(int width, int height, double dx, double dy, std::vector<float> heights)
    : Heightfield(width, height, dx, dy) {
  if (heights.size() != heights_.size())
    throw InvalidInput("heightfield: expected " + std::to_string(heights_.size()) +
                       " heights, got " + std::to_string(heights.size()));
  heights_ = std::move(heights);
  bool any = false;
  for (std::size_t i = 0; i < heights_.size(); ++i) {
    if (!std::isfinite(heights_[i])) {
      voids_[i] = 1;
      any = true;
    }
  }
  if (any) fillVoids();
}

bool Heightfield::hasVoids() const {
  return std::any_of(voids_.begin(), voids_.end(), [](std::uint8_t v) { return v != 0; });
}

void Heightfield::setVoid(int col, int row) { voids_[index(col, row)] = 1; }

Heightfield Heightfield::crop(int x0, int y0, int w, int h) const {
  if (x0 < 0 || y0 < 0 || w < 1 || h < 1 || x0 + w > width_ || y0 + h > height_)
    throw InvalidInput("heightfield: crop window outside the grid");
  Heightfield out(w, h, dx_, dy_);
  for (int r = 0; r < h; ++r) {
    std::copy_n(heights_.data() + index(x0, y0 + r), w, out.heights_.data() + out.index(0, r));
    std::copy_n(voids_.data() + index(x0, y0 + r), w, out.voids_.data() + out.index(0, r));
  }
  return out;
}

Heightfield Heightfield::withCellSize(double dx, double dy) const {
  checkGrid(width_, height_, dx, dy);
  Heightfield out = *this;
  out.dx_ = dx;
  out.dy_ = dy;
  return out;
}

void Heightfield::fillVoids() {
  // Breadth-first rings: each unknown sample takes the mean of its known 8-neighbours, ring by
  // ring from the void's edge inward, then a few smoothing passes over the filled samples.
  std::vector<std::uint8_t> known(size());
  for (std::size_t i = 0; i < size(); ++i) known[i] = voids_[i] ? 0 : 1;
  if (std::none_of(known.begin(), known.end(), [](std::uint8_t k) { return k; })) {
    std::fill(heights_.begin(), heights_.end(), 0.0f);
    return;
  }
  std::vector<std::size_t> ring;
  for (;;) {
    ring.clear();
    for (int r = 0; r < height_; ++r)
      for (int c = 0; c < width_; ++c) {
        if (known[index(c, r)]) continue;
        double sum = 0;
        int count = 0;
        for (int dr = -1; dr <= 1; ++dr)
          for (int dc = -1; dc <= 1; ++dc) {
            const int cc = c + dc, rr = r + dr;
            if (cc < 0 || rr < 0 || cc >= width_ || rr >= height_) continue;
            if (!known[index(cc, rr)]) continue;
            sum += heights_[index(cc, rr)];
            ++count;
          }
        if (count > 0) {
          heights_[index(c, r)] = static_cast<float>(sum / count);
          ring.push_back(index(c, r));
        }
      }
    if (ring.empty()) break;
    for (std::size_t i : ring) known[i] = 1;
  }
  for (int pass = 0; pass < 4; ++pass) {
    for (int r = 0; r < height_; ++r)
      for (int c = 0; c < width_; ++c) {
        if (!voids_[index(c, r)]) continue;
        double sum = 0;
        int count = 0;
        for (int dr = -1; dr <= 1; ++dr)
          for (int dc = -1; dc <= 1; ++dc) {
            const int cc = c + dc, rr = r + dr;
            if (cc < 0 || rr < 0 || cc >= width_ || rr >= height_) continue;
            sum += heights_[index(cc, rr)];
            ++count;
          }
        heights_[index(c, r)] = static_cast<float>(sum / count);
      }
  }
}

BigVector<Vec3> computeNormals(const Heightfield& f) {
  const int w = f.width(), h = f.height();
  BigVector<Vec3> normals(f.size());
  for (int r = 0; r < h; ++r) {
    const int r0 = std::max(r - 1, 0), r1 = std::min(r + 1, h - 1);
    for (int c = 0; c < w; ++c) {
      const int c0 = std::max(c - 1, 0), c1 = std::min(c + 1, w - 1);
      // Horn: weighted central differences over the 3x3 neighbourhood (1, 2, 1).
      auto z = [&](int cc, int rr) { return static_cast<double>(f.at(cc, rr)); };
      double dzdx = 0, dzdrow = 0;
      if (c1 > c0) {
        dzdx = ((z(c1, r0) - z(c0, r0)) + 2 * (z(c1, r) - z(c0, r)) + (z(c1, r1) - z(c0, r1))) /
               (4.0 * (c1 - c0) * f.dx());
      }
      if (r1 > r0) {
        dzdrow = ((z(c0, r1) - z(c0, r0)) + 2 * (z(c, r1) - z(c, r0)) + (z(c1, r1) - z(c1, r0))) /
                 (4.0 * (r1 - r0) * f.dy());
      }
      const double dzdy = -dzdrow;  // rows run south, y runs north
      const double inv = 1.0 / std::sqrt(dzdx * dzdx + dzdy * dzdy + 1.0);
      normals[f.index(c, r)] = {static_cast<float>(-dzdx * inv), static_cast<float>(-dzdy * inv),
                                static_cast<float>(inv)};
    }
  }
  return normals;
}

}  // namespace terralux
