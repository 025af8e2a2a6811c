// What lighting needs from the terrain, computed once per tile and kept (cached) while the
// time of day, the sky and the switches change: normals, raw horizons, the effective horizons
// as sky-table indices, the sky view factor and the normal-table index of each texel.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "engine/executor.h"
#include "engine/heightfield.h"
#include "engine/horizon.h"

namespace terralux {

struct LightingGeometry {
  LightingGeometry() = default;
  // Computes everything from a heightfield and its horizons (same size).
  LightingGeometry(const Heightfield& field, HorizonField horizons, Executor& executor);
  // The part of this geometry in columns [x0, x0 + w) and rows [y0, y0 + h), which must lie
  // inside it: a tile cut from a whole level, identical value for value.
  LightingGeometry window(int x0, int y0, int w, int h) const;

  int width = 0, height = 0, directions = 0;
  std::size_t texels() const { return static_cast<std::size_t>(width) * height; }
  HorizonField horizons;            // raw horizon angles (radians), for sun shadows
  // [i * directions + k]: SkySectorTable::horizonIndex of max(h_k, t_k, 0).
  BigVector<std::uint16_t> skyIndex;
  BigVector<Vec3> normals;        // unit normals
  BigVector<float> svf;           // sky view factor in [0, 1]; NaN on voids
  std::vector<std::uint8_t> voids;  // 1 = nodata
  std::vector<std::uint8_t> normalIndex;  // entry of the seed's 256-entry normal table

  // Recomputes the per-texel values that follow from normals, horizons and voids (sky
  // indices, SVF, normal-table entry): for every texel, or only where `only` is non-zero.
  void derive(std::span<const std::uint8_t> only, Executor& executor);
};

// The sky view factor alone, the same values as LightingGeometry's svf without the sky
// indices and normal-table entries that it would not use (terralux-bake svf).
BigVector<float> skyViewFactors(const Heightfield& field, const HorizonField& horizons,
                                Executor& executor);
// The same from the texels' unit normals and void mask (one each per texel of `horizons`):
// for normals taken elsewhere, as a global raster's across its seam.
BigVector<float> skyViewFactors(std::span<const Vec3> normals, std::span<const std::uint8_t> voids,
                                const HorizonField& horizons, Executor& executor);

}  // namespace terralux
