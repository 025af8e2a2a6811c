// terralux-bake's inputs: the terrain (a raster or the demo), the horizon options, the sun
// and the lighting parameters from the command line, and the horizons on the terrain's grid.
#pragma once

#include <chrono>
#include <string>
#include <vector>

#include "engine/executor.h"
#include "engine/horizon.h"
#include "engine/lightmap.h"
#include "geo/raster_io.h"
#include "geo/sun_position.h"
#include "common/options.h"

namespace terralux::tools {

// One line of progress on stderr.
void progress(const std::string& msg);
double secondsSince(std::chrono::steady_clock::time_point t0);

// A raster (any GDAL format), or demo[:SIZE[:SEED]]: the embedded procedural terrain.
geo::Terrain loadTerrain(const std::string& dem);
// --fill-voids: the terrain with its voids filled as gdal_fillnodata.py does (--fill-distance,
// --fill-smoothing), so that every product is that of the filled DEM; `voids` is set to the
// DEM's voids (1 where it had one) for the outputs: with --void-mask nodata they are written
// as nodata there, with band as they are, beside a mask band. Without --fill-voids the terrain
// as it is and `voids` empty; --fill-* or --void-mask alone are refused.
geo::Terrain withFilledVoids(geo::Terrain t, const options::Options& o,
                             std::vector<std::uint8_t>& voids);
HorizonOptions horizonOptions(const options::Options& o, const geo::Terrain& t);
// Horizons along the grid on the terrain's own metric: on a geographic raster each row's cell
// size (engine/latitude_strips.h), elsewhere the raster's one.
HorizonField gridHorizons(const HorizonMethod& method, const geo::Terrain& t,
                          const HorizonOptions& ho, const options::Options& o, Executor& ex);
// The horizon at the sun's own grid azimuth on the grid the lighting uses (padded by `pad`
// columns each side as a global raster's is).
std::vector<float> sunHorizon(const HorizonMethod& method, const geo::Terrain& t,
                              const HorizonOptions& ho, const options::Options& o,
                              double gridAzimuth, int pad, Executor& ex);
geo::UtcTime parseTime(const options::Options& o);
// The sun from --sun, or from --time at the raster's centre, as {grid azimuth, elevation}
// in degrees.
std::vector<double> sunAngles(const options::Options& o, const geo::Terrain& t, bool required);
LightingParams lightingParams(const options::Options& o, const std::vector<double>& sun);

}  // namespace terralux::tools
