#include "engine/east_west_wrap.h"

#include <algorithm>
#include <cmath>

namespace terralux {

namespace {

void checkMargin(int margin, int width) {
  if (margin < 0 || margin > width)
    throw InvalidInput("east-west wrap: margin " + std::to_string(margin) +
                       " outside [0, width " + std::to_string(width) + "]");
}

// Column of the closed field under padded column c.
int wrapped(int c, int margin, int width) { return ((c - margin) % width + width) % width; }

}  // namespace

Heightfield wrapColumns(const Heightfield& f, int margin) {
  checkMargin(margin, f.width());
  const int w = f.width() + 2 * margin;
  std::vector<float> heights(static_cast<std::size_t>(w) * f.height());
  for (int r = 0; r < f.height(); ++r)
    for (int c = 0; c < w; ++c)
      heights[static_cast<std::size_t>(r) * w + c] = f.at(wrapped(c, margin, f.width()), r);
  // Heights come already filled under voids; the mask is copied, not refilled.
  Heightfield out(w, f.height(), f.dx(), f.dy(), std::move(heights));
  if (f.hasVoids())
    for (int r = 0; r < f.height(); ++r)
      for (int c = 0; c < w; ++c)
        if (f.isVoid(wrapped(c, margin, f.width()), r)) out.setVoid(c, r);
  return out;
}

HorizonField wrapColumns(const HorizonField& h, int margin) {
  checkMargin(margin, h.width());
  const int w = h.width() + 2 * margin;
  HorizonField out(h.directions(), w, h.height());
  for (int k = 0; k < h.directions(); ++k) {
    out.setAzimuth(k, h.azimuth(k));
    const auto from = h.plane(k);
    const auto to = out.plane(k);
    for (int r = 0; r < h.height(); ++r)
      for (int c = 0; c < w; ++c)
        to[static_cast<std::size_t>(r) * w + c] =
            from[static_cast<std::size_t>(r) * h.width() + wrapped(c, margin, h.width())];
  }
  return out;
}

HorizonField cropColumns(const HorizonField& padded, int margin, int width) {
  if (margin < 0 || width < 1 || margin + width > padded.width())
    throw InvalidInput("east-west wrap: crop outside the padded horizons");
  HorizonField out(padded.directions(), width, padded.height());
  for (int k = 0; k < padded.directions(); ++k) {
    out.setAzimuth(k, padded.azimuth(k));
    const auto from = padded.plane(k);
    const auto to = out.plane(k);
    for (int r = 0; r < padded.height(); ++r)
      std::copy_n(from.begin() + static_cast<std::ptrdiff_t>(r) * padded.width() + margin, width,
                  to.begin() + static_cast<std::ptrdiff_t>(r) * width);
  }
  return out;
}

int wrapMargin(const Heightfield& f, const HorizonOptions& o) {
  const double columns = std::ceil(horizonReach(f, o) / f.dx()) + 1;
  return columns >= f.width() ? f.width() : static_cast<int>(columns);
}

EastWestWrap::EastWestWrap(const HorizonMethod& inner)
    : inner_(inner), name_(std::string(inner.name()) + "+wrap") {}

HorizonField EastWestWrap::compute(const Heightfield& field, const HorizonOptions& options,
                                   Executor& executor) const {
  const int margin = wrapMargin(field, options);
  return cropColumns(inner_.compute(wrapColumns(field, margin), options, executor), margin,
                     field.width());
}

}  // namespace terralux
