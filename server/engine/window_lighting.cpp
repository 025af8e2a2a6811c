#include "engine/window_lighting.h"

#include <algorithm>
#include <vector>

#include "engine/direct_light.h"
#include "engine/errors.h"

namespace terralux {

int relightApron(const LightingParams& params) {
  return params.interreflection == InterreflectionMode::kNeighbourhood
             ? params.interreflection_radius
             : 0;
}

Lightmap relightWindow(const LightingGeometry& g, const SampleRect& w,
                       const LightingParams& params) {
  if (w.empty() || w.x0 < 0 || w.y0 < 0 || w.x1 > g.width || w.y1 > g.height)
    throw InvalidInput("relightWindow: the window is empty or outside the geometry");
  const int apron = relightApron(params);
  const int x0 = std::max(0, w.x0 - apron), y0 = std::max(0, w.y0 - apron);
  const int x1 = std::min(g.width, w.x1 + apron), y1 = std::min(g.height, w.y1 + apron);
  const LightingGeometry part = g.window(x0, y0, x1 - x0, y1 - y0);
  InlineExecutor inline_;
  LightingParams p = params;
  p.interreflection_texels = {w.x0 - x0, w.y0 - y0, w.x1 - x0, w.y1 - y0};
  std::vector<float> sunHorizon;  // the sun's own horizon, cut to the part as the geometry is
  if (!params.sun_horizon.empty()) {
    requireSunHorizonFits(g, params.sun_horizon);
    sunHorizon.reserve(part.texels());
    for (int r = y0; r < y1; ++r) {
      const auto row = params.sun_horizon.begin() + static_cast<std::ptrdiff_t>(r) * g.width;
      sunHorizon.insert(sunHorizon.end(), row + x0, row + x1);
    }
    p.sun_horizon = sunHorizon;
  }
  Lightmap lit = relight(part, p, inline_);
  Lightmap out;
  out.width = w.x1 - w.x0;
  out.height = w.y1 - w.y0;
  out.albedo = lit.albedo;
  out.interreflection_bound = lit.interreflection_bound;
  out.interreflection_skipped = lit.interreflection_skipped;
  out.irradiance.resize(static_cast<std::size_t>(out.width) * out.height);
  for (int r = 0; r < out.height; ++r)
    std::copy_n(lit.irradiance.begin() +
                    static_cast<std::ptrdiff_t>(w.y0 - y0 + r) * part.width + (w.x0 - x0),
                out.width, out.irradiance.begin() + static_cast<std::ptrdiff_t>(r) * out.width);
  return out;
}

}  // namespace terralux
