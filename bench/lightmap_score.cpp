#include "lightmap_score.h"

#include <algorithm>
#include <chrono>
#include <cmath>

namespace terralux::bench {

namespace {
using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}
}  // namespace

std::vector<Texel> evaluationTexels(const Heightfield& f, int stride, int margin) {
  std::vector<Texel> out;
  for (int r = margin; r < f.height() - margin; r += stride)
    for (int c = margin; c < f.width() - margin; c += stride)
      if (!f.isVoid(c, r)) out.push_back({c, r});
  return out;
}

std::vector<LightingState> scoredLightings() {
  std::vector<LightingState> out;
  for (const auto& [az, el] : {std::pair{135.0, 12.0}, {250.0, 30.0}, {80.0, 5.0}}) {
    LightingState s;
    s.name = "clear, sun " + std::to_string(static_cast<int>(az)) + "/" +
             std::to_string(static_cast<int>(el));
    s.params.sun_azimuth = radians(az);
    s.params.sun_elevation = radians(el);
    s.params.sky_params.model = SkyModelKind::kClear;
    out.push_back(s);
  }
  LightingState overcast;
  overcast.name = "overcast";
  overcast.params.sun = false;
  overcast.params.sky_params.model = SkyModelKind::kOvercast;
  out.push_back(overcast);
  return out;
}

LightmapTruth traceTruth(const Heightfield& f, std::vector<Texel> texels,
                         const std::vector<LightingState>& states,
                         const reference::PathTracerOptions& options, Executor& executor) {
  const auto t0 = Clock::now();
  LightmapTruth truth;
  truth.texels = std::move(texels);
  const std::size_t n = truth.texels.size();
  double diff = 0, sum = 0;
  for (const LightingState& s : states) {
    std::vector<Rgb> runs[2];
    for (int run = 0; run < 2; ++run) {
      reference::PathTracerOptions o = options;
      o.seed = options.seed + static_cast<std::uint32_t>(run);
      const reference::PathTracer tracer(f, s.params, o);
      runs[run].resize(n);
      executor.parallelFor(n, [&](std::size_t i0, std::size_t i1) {
        for (std::size_t i = i0; i < i1; ++i)
          runs[run][i] = tracer.irradiance(truth.texels[i].col, truth.texels[i].row);
      });
    }
    std::vector<Rgb> mean(n);
    for (std::size_t i = 0; i < n; ++i)
      for (int c = 0; c < 3; ++c) {
        mean[i][c] = 0.5f * (runs[0][i][c] + runs[1][i][c]);
        diff += std::pow(runs[0][i][c] - runs[1][i][c], 2);
        sum += std::pow(mean[i][c], 2);
      }
    truth.irradiance.push_back(std::move(mean));
  }
  truth.noise = sum > 0 ? std::sqrt(diff / sum) / 2 : 0;
  truth.seconds = since(t0);
  return truth;
}

LightmapError scoreLightmap(const LightingGeometry& g, const LightmapTruth& truth,
                            const std::vector<LightingState>& states, InterreflectionMode form,
                            Executor& executor,
                            const std::vector<std::vector<float>>& sunHorizons) {
  LightmapError out;
  double sq = 0, ref = 0;
  std::vector<double> relative;
  for (std::size_t s = 0; s < states.size(); ++s) {
    LightingParams p = states[s].params;
    p.interreflection = form;
    if (!sunHorizons.empty()) p.sun_horizon = sunHorizons[s];
    Lightmap lm;
    std::vector<double> times;
    for (int i = 0; i < 3; ++i) {
      const auto t0 = Clock::now();
      relight(g, p, executor, lm);
      times.push_back(since(t0));
    }
    std::sort(times.begin(), times.end());
    out.seconds += times[1] / static_cast<double>(states.size());
    for (std::size_t i = 0; i < truth.texels.size(); ++i) {
      const Rgb e = lm.irradiance[static_cast<std::size_t>(truth.texels[i].row) * g.width +
                                  truth.texels[i].col];
      const Rgb t = truth.irradiance[s][i];
      double de = 0, te = 0;
      for (int c = 0; c < 3; ++c) {
        sq += std::pow(e[c] - t[c], 2);
        ref += std::pow(t[c], 2);
        de += e[c];
        te += t[c];
      }
      if (te > 0) relative.push_back(std::fabs(de - te) / te);
    }
  }
  out.rms = ref > 0 ? std::sqrt(sq / ref) : 0;
  if (!relative.empty()) {
    std::sort(relative.begin(), relative.end());
    out.p99 = relative[static_cast<std::size_t>(0.99 * static_cast<double>(relative.size() - 1))];
  }
  return out;
}

std::vector<std::vector<float>> sunHorizons(const HorizonMethod& method, const Heightfield& field,
                                            const HorizonOptions& options,
                                            const std::vector<LightingState>& states,
                                            Executor& executor, double* seconds) {
  std::vector<std::vector<float>> out;
  const auto t0 = Clock::now();
  for (const LightingState& s : states)
    out.push_back(method.computeAlong(field, options, s.params.sun_azimuth, executor));
  if (seconds) *seconds = since(t0) / static_cast<double>(std::max<std::size_t>(states.size(), 1));
  return out;
}

}  // namespace terralux::bench
