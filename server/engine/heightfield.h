// A regular grid of terrain heights: the input of every lighting computation.
#pragma once

#include <cstdint>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "engine/big_buffer.h"
#include "engine/errors.h"
#include "engine/math.h"

namespace terralux {

// Samples [x0, x1) x [y0, y1) of a grid.
struct SampleRect {
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  bool empty() const { return x1 <= x0 || y1 <= y0; }
  bool operator==(const SampleRect&) const = default;
};

// Heights in metres on a grid of width x height samples, row-major, row 0 the northern edge
// (as in a north-up raster). Sample (col, row) lies at x = col * dx (east),
// y = -row * dy (north), in metres. dx and dy are the metric cell sizes, > 0, and may differ.
// Voids (nodata) are flagged in a mask; their heights are filled (fillVoids) so that occlusion
// never sees NaN, and every output keeps them as nodata.
class Heightfield {
 public:
  Heightfield() = default;
  // A flat field of zeros. Throws InvalidInput for an empty grid or a cell size that is not
  // finite and > 0.
  Heightfield(int width, int height, double dx, double dy);
  // Takes heights.size() == width * height values. Non-finite heights become voids (and are
  // filled); this never throws for the values themselves.
  Heightfield(int width, int height, double dx, double dy, std::vector<float> heights);

  int width() const { return width_; }
  int height() const { return height_; }
  double dx() const { return dx_; }
  double dy() const { return dy_; }
  std::size_t size() const { return heights_.size(); }
  std::size_t index(int col, int row) const {
    return static_cast<std::size_t>(row) * static_cast<std::size_t>(width_) +
           static_cast<std::size_t>(col);
  }

  float at(int col, int row) const { return heights_[index(col, row)]; }
  void set(int col, int row, float h) { heights_[index(col, row)] = h; }
  std::span<const float> heights() const { return heights_; }
  std::span<float> heights() { return heights_; }

  bool isVoid(int col, int row) const { return voids_[index(col, row)] != 0; }
  std::span<const std::uint8_t> voidMask() const { return voids_; }
  bool hasVoids() const;
  // Samples [x0, x0 + w) x [y0, y0 + h), which must lie inside: heights (filled) and voids
  // as they are here, same cell size.
  Heightfield crop(int x0, int y0, int w, int h) const;
  // The same samples (heights, voids) at another metric cell size (metres, finite and > 0).
  Heightfield withCellSize(double dx, double dy) const;
  // Marks the sample as void; call fillVoids() before computing horizons.
  void setVoid(int col, int row);

  // Replaces the heights under voids by a smooth fill from the valid neighbours (repeated
  // averaging outward from the edge of each void), so that rays cross voids without NaN.
  // A field that is all void becomes flat at 0.
  void fillVoids();

 private:
  int width_ = 0, height_ = 0;
  double dx_ = 1, dy_ = 1;
  std::vector<float> heights_;
  std::vector<std::uint8_t> voids_;
};

// Unit surface normals (x east, y north, z up) from the 3x3 neighbourhood of each sample
// (Horn's weights; one-sided differences on the border). Exact for planes.
BigVector<Vec3> computeNormals(const Heightfield& field);

}  // namespace terralux
