#include "engine/blended_runs.h"

#include <algorithm>
#include <cmath>

namespace terralux {

HorizonField blendRuns(int runs, std::span<const float> place,
                       const std::function<HorizonField(int)>& run, Executor& ex) {
  if (runs < 1) throw InvalidInput("blended runs: at least one run is needed");
  HorizonField out;
  for (int j = 0; j < runs; ++j) {
    const HorizonField r = run(j);
    if (r.texels() != place.size()) throw InvalidInput("blended runs: a run of another size");
    if (j == 0) {
      out = HorizonField(r.directions(), r.width(), r.height(), r.azimuth(0));
      for (int k = 0; k < out.directions(); ++k) std::fill_n(out.plane(k).data(), out.texels(), 0.0f);
    }
    for (int k = 0; k < out.directions(); ++k) {
      const auto src = r.plane(k);
      const auto dst = out.plane(k);
      ex.parallelFor(place.size(), [&](std::size_t i0, std::size_t i1) {
        for (std::size_t i = i0; i < i1; ++i) {
          const float w = 1.0f - std::fabs(place[i] - static_cast<float>(j));
          if (w > 0) dst[i] += w * src[i];
        }
      });
    }
  }
  return out;
}

}  // namespace terralux
