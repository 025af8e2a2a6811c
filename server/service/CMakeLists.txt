# The gRPC tile service: terrain registry, geometry cache, worker pool, the service itself.
find_package(OpenEXR CONFIG REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(HIREDIS REQUIRED IMPORTED_TARGET hiredis)  # leases shared by replicas (--redis)
add_library(terralux_service
  worker_pool.cpp
  disk_cache.cpp
  shared_horizons.cpp
  redis_leases.cpp
  served_terrain.cpp
  filled_terrains.cpp
  embedded_server.cpp
  tile_geometry.cpp
  geometry_cache.cpp
  coarse_levels.cpp
  terrain_registry.cpp
  tile_encoding.cpp
  tile_compute.cpp
  tile_service.cpp
  rpc_status.cpp
  stream_lightmaps.cpp
  watch_terrain.cpp
  horizon_tile.cpp
  terrain_edits.cpp
  change_feed.cpp
  request_log.cpp
  request_translation.cpp
  sky_table.cpp
  listener.cpp
  memory_budget.cpp
  call_bounds.cpp
  terrain_loads.cpp
  unparseable_requests.cpp
)
target_include_directories(terralux_service PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/server>
  $<INSTALL_INTERFACE:include/terralux>)
target_link_libraries(terralux_service PUBLIC terralux_geo terralux_proto
  PRIVATE OpenEXR::OpenEXR PkgConfig::HIREDIS terralux_warnings)
