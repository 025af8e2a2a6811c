#include "engine/terrain_edit.h"

#include <cmath>
#include <cstring>
#include <limits>
#include <string>

#include "engine/horizon_methods.h"

namespace terralux {

void HeightEdit::validate(int width, int height) const {
  if (rect.empty() || rect.x0 < 0 || rect.y0 < 0 || rect.x1 > width || rect.y1 > height)
    throw InvalidInput("edit: rectangle [" + std::to_string(rect.x0) + ", " +
                       std::to_string(rect.x1) + ") x [" + std::to_string(rect.y0) + ", " +
                       std::to_string(rect.y1) + ") is empty or outside the " +
                       std::to_string(width) + " x " + std::to_string(height) + " terrain");
  const std::size_t n =
      static_cast<std::size_t>(rect.x1 - rect.x0) * static_cast<std::size_t>(rect.y1 - rect.y0);
  if (values.size() != 1 && values.size() != n)
    throw InvalidInput("edit: " + std::to_string(values.size()) + " values for a rectangle of " +
                       std::to_string(n) + " samples (give one value or one per sample)");
  for (float v : values)
    if (std::isinf(v) || (mode == EditMode::kAdd && std::isnan(v)))
      throw InvalidInput("edit: values must be finite (NaN only when setting, for a void)");
}

Heightfield applyEdit(const Heightfield& field, const HeightEdit& edit) {
  edit.validate(field.width(), field.height());
  std::vector<float> raw(field.heights().begin(), field.heights().end());
  const auto voids = field.voidMask();
  for (std::size_t i = 0; i < raw.size(); ++i)
    if (voids[i]) raw[i] = std::numeric_limits<float>::quiet_NaN();
  const int w = edit.rect.x1 - edit.rect.x0;
  for (int r = edit.rect.y0; r < edit.rect.y1; ++r)
    for (int c = edit.rect.x0; c < edit.rect.x1; ++c) {
      const std::size_t j = edit.values.size() == 1
                                ? 0
                                : static_cast<std::size_t>(r - edit.rect.y0) * w + (c - edit.rect.x0);
      float& h = raw[field.index(c, r)];
      const bool wasVoid = std::isnan(h);
      h = edit.mode == EditMode::kSet ? edit.values[j] : h + edit.values[j];
      // A sum past the largest float would make a void nobody asked for.
      if (std::isinf(h) || (edit.mode == EditMode::kAdd && std::isnan(h) && !wasVoid))
        throw InvalidInput("edit: adding " + std::to_string(edit.values[j]) +
                           " takes the height at (" + std::to_string(c) + ", " +
                           std::to_string(r) + ") past the largest float; heights must stay "
                           "finite");
    }
  return Heightfield(field.width(), field.height(), field.dx(), field.dy(), std::move(raw));
}

SampleRect changedSamples(const Heightfield& before, const Heightfield& after) {
  if (before.width() != after.width() || before.height() != after.height())
    throw InvalidInput("edit: fields of different shapes");
  SampleRect out{after.width(), after.height(), 0, 0};
  for (int r = 0; r < after.height(); ++r)
    for (int c = 0; c < after.width(); ++c) {
      const std::size_t i = after.index(c, r);
      if (before.heights()[i] == after.heights()[i] &&
          before.voidMask()[i] == after.voidMask()[i])
        continue;
      out.x0 = std::min(out.x0, c);
      out.y0 = std::min(out.y0, r);
      out.x1 = std::max(out.x1, c + 1);
      out.y1 = std::max(out.y1, r + 1);
    }
  return out.empty() ? SampleRect{} : out;
}

std::vector<std::uint8_t> texelsSeeing(const Heightfield& field, int directions,
                                       const SampleRect& dirty, double azimuthOffset) {
  std::vector<std::uint8_t> mask(field.size());
  const HorizonField azimuths(directions, 1, 1, azimuthOffset);
  std::vector<double> az(directions);
  for (int k = 0; k < directions; ++k) az[k] = azimuths.azimuth(k);
  detail::markTexelsSeeing(field, az, dirty, mask);
  return mask;
}

GeometryUpdate updateGeometry(const LightingGeometry& before, const Heightfield& after,
                              const SampleRect& dirty, const HorizonOptions& options,
                              Executor& executor) {
  options.validate();
  if (before.width != after.width() || before.height != after.height())
    throw InvalidInput("edit: geometry and field differ in size");
  GeometryUpdate out{before, std::vector<std::uint8_t>(before.texels()), 0};
  if (dirty.empty()) return out;
  LightingGeometry& g = out.geometry;
  const int d = g.directions;
  std::vector<double> azimuths(d);
  std::vector<std::span<float>> planes(d);
  for (int k = 0; k < d; ++k) {
    azimuths[k] = g.horizons.azimuth(k);
    planes[k] = g.horizons.plane(k);
  }
  out.horizonTexels = detail::sweepDirectionsSeeing(after, azimuths, options.dropCoefficient(),
                                                    planes, dirty, executor);
  const auto voids = after.voidMask();
  if (after.hasVoids())
    for (int k = 0; k < d; ++k)
      for (std::size_t i = 0; i < voids.size(); ++i)
        if (voids[i]) planes[k][i] = std::numeric_limits<float>::quiet_NaN();
  g.normals = computeNormals(after);
  g.voids.assign(voids.begin(), voids.end());
  // Changed: any horizon, the normal or the void flag differs (bit for bit, so NaN == NaN).
  executor.parallelFor(g.texels(), [&](std::size_t i0, std::size_t i1) {
    for (std::size_t i = i0; i < i1; ++i) {
      bool differs = g.voids[i] != before.voids[i] ||
                     std::memcmp(&g.normals[i], &before.normals[i], sizeof(Vec3)) != 0;
      for (int k = 0; k < d && !differs; ++k)
        differs = std::memcmp(&g.horizons.plane(k)[i], &before.horizons.plane(k)[i],
                              sizeof(float)) != 0;
      out.changed[i] = differs;
    }
  });
  g.derive(out.changed, executor);
  return out;
}

}  // namespace terralux
