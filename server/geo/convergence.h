// Meridian convergence across a raster, for horizons labelled with true azimuths
// (engine/true_azimuth.h), from the raster's own CRS through GDAL's transforms.
#pragma once

#include "engine/true_azimuth.h"
#include "geo/raster_io.h"

namespace terralux::geo {

// gamma (radians; the bearing of grid north clockwise from true north, so that a true azimuth
// A is grid azimuth A - gamma) at the centres of texels every `step` texels of a width x
// height raster. Constant 0 for geographic rasters, local grids and CRSs GDAL cannot
// transform to WGS 84.
ConvergenceMap convergenceMap(const Georeference& georef, int width, int height, int step = 32);

}  // namespace terralux::geo
