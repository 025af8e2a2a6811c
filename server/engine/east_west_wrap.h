// Fields whose columns close on themselves: a global geographic raster (longitudes spanning
// exactly 360 degrees), where the column east of the last is the first. Horizons and lighting
// are made continuous across that seam (the antimeridian) by padding the field with the
// columns of the other side, computing as usual, and cropping back.
#pragma once

#include <span>
#include <string_view>
#include <vector>

#include "engine/horizon.h"

namespace terralux {

// `field` with `margin` columns of the other side on each side: padded column c is column
// (c - margin) mod width. Heights and voids as they are; the same cell size. margin in
// [0, width] (a margin of width repeats the whole field once each side).
Heightfield wrapColumns(const Heightfield& field, int margin);
// The same for horizons: they are as periodic as the field they are of.
HorizonField wrapColumns(const HorizonField& horizons, int margin);
// Columns [margin, margin + width) of a padded field's horizons, and of per-texel values
// (row-major, paddedWidth values a row): undoes the padding.
HorizonField cropColumns(const HorizonField& padded, int margin, int width);
template <class T>
std::vector<T> cropColumns(std::span<const T> padded, int paddedWidth, int margin, int width) {
  const std::size_t rows = padded.size() / static_cast<std::size_t>(paddedWidth);
  std::vector<T> out;
  out.reserve(rows * static_cast<std::size_t>(width));
  for (std::size_t r = 0; r < rows; ++r) {
    const auto row = padded.begin() + static_cast<std::ptrdiff_t>(r * paddedWidth + margin);
    out.insert(out.end(), row, row + width);
  }
  return out;
}

// Columns of padding for horizonReach (horizon.h) at the field's dx: every ray sees as far
// past the seam as it needs; at most the field's width.
int wrapMargin(const Heightfield& field, const HorizonOptions& options);

// Any horizon method on a field whose columns wrap: pads by wrapMargin, computes, crops.
// Its name is the inner method's with "+wrap" (disk-cache keys tell the two apart).
class EastWestWrap : public HorizonMethod {
 public:
  explicit EastWestWrap(const HorizonMethod& inner);
  std::string_view name() const override { return name_; }
  std::string_view description() const override { return inner_.description(); }
  bool exact() const override { return inner_.exact(); }
  HorizonField compute(const Heightfield& field, const HorizonOptions& options,
                       Executor& executor) const override;

 private:
  const HorizonMethod& inner_;
  std::string name_;
};

}  // namespace terralux
