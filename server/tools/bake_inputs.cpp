// terralux-bake's inputs: the terrain, the horizon and lighting options, and the horizons on
// the terrain's own grid.
#include "bake_inputs.h"

#include <cmath>
#include <cstdio>
#include <limits>

#include "engine/east_west_wrap.h"
#include "engine/latitude_strips.h"
#include "engine/terrain_generator.h"
#include "geo/convergence.h"
#include "geo/sun_position.h"
#include "geo/void_fill.h"

namespace terralux::tools {

using options::Options;
using options::UsageError;

void progress(const std::string& msg) { std::fprintf(stderr, "terralux-bake: %s\n", msg.c_str()); }

double secondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

geo::Terrain loadTerrain(const std::string& dem) {
  if (dem == "demo" || dem.rfind("demo:", 0) == 0) {
    TerrainSpec spec;
    if (dem.size() > 5) {
      const std::string rest = dem.substr(5);
      const auto colon = rest.find(':');
      try {
        spec.width = spec.height = std::stoi(rest.substr(0, colon));
        if (colon != std::string::npos)
          spec.seed = static_cast<std::uint32_t>(std::stoul(rest.substr(colon + 1)));
      } catch (const std::exception&) {
        throw UsageError("--dem: '" + dem + "' is not demo[:SIZE[:SEED]]");
      }
      if (spec.width < 2 || spec.width > 16384)
        throw UsageError("--dem: demo size must be in [2, 16384]");
    }
    geo::Terrain t;
    t.field = generateTerrain(spec);
    t.georef.geotransform = {0, spec.cell_size, 0, 0, 0, -spec.cell_size};
    t.description = "demo terrain " + std::to_string(spec.width) + " x " +
                    std::to_string(spec.height) + ", seed " + std::to_string(spec.seed);
    return t;
  }
  geo::requireRaster(dem);
  return geo::readTerrain(dem);
}

geo::Terrain withFilledVoids(geo::Terrain t, const Options& o,
                             std::vector<std::uint8_t>& voids) {
  voids.clear();
  if (!o.has("fill-voids")) {
    for (const char* name : {"fill-distance", "fill-smoothing", "void-mask"})
      if (o.has(name)) throw UsageError(std::string("--") + name + " needs --fill-voids");
    return t;
  }
  const geo::VoidFill fill{o.number("fill-distance"),
                           static_cast<int>(o.integer("fill-smoothing"))};
  Heightfield& f = t.field;
  if (!f.hasVoids()) return t;
  voids.assign(f.voidMask().begin(), f.voidMask().end());
  std::vector<float> heights(f.heights().begin(), f.heights().end());
  for (std::size_t i = 0; i < heights.size(); ++i)
    if (voids[i]) heights[i] = std::numeric_limits<float>::quiet_NaN();
  const std::int64_t filled = geo::fillVoids(heights, f.width(), f.height(), fill);
  f = Heightfield(f.width(), f.height(), f.dx(), f.dy(), std::move(heights));
  t.description += ", " + std::to_string(filled) + " void samples filled";
  return t;
}

HorizonOptions horizonOptions(const Options& o, const geo::Terrain& t) {
  HorizonOptions h;
  h.directions = static_cast<int>(o.integer("directions"));
  h.max_distance = o.number("max-distance", h.max_distance);
  h.curvature = t.georef.hasCrs();
  if (o.has("curvature")) h.curvature = true;
  if (o.has("no-curvature")) h.curvature = false;
  if (o.has("curvature") && o.has("no-curvature"))
    throw UsageError("--curvature and --no-curvature contradict each other");
  h.refraction = o.number("refraction");
  h.validate();
  const std::string method = o.text("method");
  if (method == "seed" && o.has("max-distance"))
    progress("warning: seed's two directions along the sun's path search the full distance");
  if (method == "seed" && o.has("directions"))
    progress("warning: seed always uses its 8 directions; --directions is unused");
  return h;
}

// Horizons along the grid on the terrain's own metric: on a geographic raster each row's cell
// size (engine/latitude_strips.h), elsewhere the raster's one.
HorizonField gridHorizons(const HorizonMethod& method, const geo::Terrain& t,
                          const HorizonOptions& ho, const Options& o, Executor& ex) {
  if (t.row_dx.empty()) return method.compute(t.field, ho, ex);
  const double tolerance = o.number("latitude-tolerance");
  progress("geographic: " + std::to_string(latitudeKnots(t.row_dx, t.row_dy, tolerance).size()) +
           " runs for each row's own cell size");
  return latitudeTrueHorizons(method, t.field, t.row_dx, t.row_dy, ho, tolerance, ex);
}

// The horizon at the sun's own grid azimuth on the grid the lighting uses (padded as it is):
// the method's one-direction walk, or on geographic and global rasters the same path as the
// lighting's horizons turned onto it (4 directions).
std::vector<float> sunHorizon(const HorizonMethod& method, const geo::Terrain& t,
                              const HorizonOptions& ho, const Options& o, double gridAzimuth,
                              int pad, Executor& ex) {
  if (t.row_dx.empty() && pad == 0) return method.computeAlong(t.field, ho, gridAzimuth, ex);
  HorizonField along = gridHorizons(method, t, ho.turnedOnto(gridAzimuth), o, ex);
  return pad > 0 ? wrapColumns(along, pad).planeCopy(0) : along.planeCopy(0);
}

geo::UtcTime parseTime(const Options& o) {
  try {
    return geo::parseIso8601(o.required("time"));
  } catch (const std::invalid_argument& e) {
    throw UsageError(std::string("--time: ") + e.what());
  }
}

// The sun from --sun, or from --time at the raster's centre, as {grid azimuth, elevation}:
// azimuths are given (and computed) from true north, and a projected grid's north is off true
// north by the meridian convergence gamma, so the grid azimuth is the true one minus gamma.
std::vector<double> sunAngles(const Options& o, const geo::Terrain& t, bool required) {
  if (o.has("sun") && o.has("time")) throw UsageError("give --sun or --time, not both");
  if (required && !o.has("sun") && !o.has("time"))
    throw UsageError("--sun AZ,EL (or --time) is required");
  std::vector<double> sun = o.has("sun") ? o.numbers("sun") : std::vector<double>{135, 35};
  if (o.has("time")) {
    const auto centre = centreLatLon(t.georef, t.field.width(), t.field.height());
    if (!centre)
      throw UsageError(t.georef.hasCrs()
                           ? "--time: the raster's CRS gives no latitude and longitude for its "
                             "centre; use --sun"
                           : "--time needs a georeferenced raster (this one has no CRS); use --sun");
    geo::Observer where;
    where.latitude_deg = centre->first;
    where.longitude_deg = centre->second;
    const geo::SunPosition p = geo::sunPosition(parseTime(o), where);
    progress("sun at " + o.text("time") + " over " + std::to_string(where.latitude_deg) +
             ", " + std::to_string(where.longitude_deg) + ": azimuth " +
             std::to_string(p.azimuth_deg) + ", elevation " + std::to_string(p.elevation_deg));
    sun = {p.azimuth_deg, p.elevation_deg};
  }
  const double gamma = geo::meridianConvergenceDeg(t.georef, t.field.width(), t.field.height());
  if (gamma != 0)
    progress("meridian convergence " + std::to_string(gamma) + " degrees: grid azimuth " +
             std::to_string(std::fmod(sun[0] - gamma + 360.0, 360.0)));
  sun[0] = std::fmod(sun[0] - gamma + 360.0, 360.0);
  return sun;
}

LightingParams lightingParams(const Options& o, const std::vector<double>& sun) {
  LightingParams p;
  p.sun_azimuth = radians(sun[0]);
  p.sun_elevation = radians(sun[1]);
  p.sun_radius = radians(o.number("sun-radius"));
  p.sun = !o.has("no-sun");
  p.sky = !o.has("no-sky");
  p.sky_params.model = skyModelFromName(o.text("sky"));
  p.sky_params.turbidity = o.number("turbidity");
  if (o.has("sky-radiance")) {
    const float l = static_cast<float>(o.number("sky-radiance", 0));
    p.sky_params.uniform_radiance = {l, l, l};
    p.sky_params.overcast_zenith_radiance = l;
  }
  p.interreflection = interreflectionFromName(o.text("interreflection"));
  if (o.has("albedo")) {
    const auto a = o.numbers("albedo");
    p.albedo = {static_cast<float>(a[0]), static_cast<float>(a[1]), static_cast<float>(a[2])};
  }
  p.normal_table = o.has("normal-table");
  p.validate();
  return p;
}

}  // namespace terralux::tools
