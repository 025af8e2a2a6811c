# The real world: GDAL rasters, OpenEXR images, GeographicLib metrics.
find_package(GDAL CONFIG REQUIRED)
find_package(OpenEXR CONFIG REQUIRED)
list(APPEND CMAKE_MODULE_PATH /usr/share/cmake/geographiclib)
find_package(GeographicLib REQUIRED)

add_library(terralux_geo
  raster_io.cpp
  raster_source.cpp
  convergence.cpp
  geodesic_rays.cpp
  exr_io.cpp
  sun_position.cpp
  regular_file.cpp
  void_fill.cpp
)
target_include_directories(terralux_geo PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/server>
  $<INSTALL_INTERFACE:include/terralux>
  PRIVATE ${GeographicLib_INCLUDE_DIRS})
target_link_libraries(terralux_geo PUBLIC terralux_engine
  PRIVATE terralux_common erfa GDAL::GDAL OpenEXR::OpenEXR ${GeographicLib_LIBRARIES}
  terralux_warnings)
