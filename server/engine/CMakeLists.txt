# The lighting engine: pure computation, no I/O, gRPC or GDAL.
add_library(terralux_engine
  executor.cpp
  heightfield.cpp
  horizon.cpp
  horizon_scan.cpp
  horizon_sweep.cpp
  sweep_layout.cpp
  sweep_radius.cpp
  sweep_near_field.cpp
  sweep_walk_lanes.cpp
  sweep_radius_lanes.cpp
  true_azimuth.cpp
  latitude_strips.cpp
  east_west_wrap.cpp
  blended_runs.cpp
  far_field.cpp
  terrain_edit.cpp
  adaptive.cpp
  lighting_geometry.cpp
  sun.cpp
  sky.cpp
  interreflection.cpp
  neighbourhood_pass.cpp
  sky_sums.cpp
  direct_light.cpp
  relight_reference.cpp
  lightmap.cpp
  window_lighting.cpp
  terrain_generator.cpp
)
target_include_directories(terralux_engine PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/server>
  $<INSTALL_INTERFACE:include/terralux>)
target_link_libraries(terralux_engine PUBLIC Threads::Threads PRIVATE terralux_warnings)
# The near field's parabola tops vectorise only with sqrt free of errno and floating-point
# exceptions not kept precise (what the selects would raise); neither changes a result: sqrt
# stays IEEE and nothing is reassociated, so every build still gives the same bits. No
# contraction into FMA, which the AVX-512 target has and the portable and AVX2 ones do not
# (with it, the AVX-512 finish differed from the portable one in 14,647 of 142,008 values).
set_source_files_properties(sweep_near_field.cpp PROPERTIES
  COMPILE_OPTIONS "-fno-math-errno;-fno-trapping-math;-ffp-contract=off")
# The walks' portable builds against their AVX2 lanes (intrinsics, never fused): no
# contraction either, so that a build with -march=native or x86-64-v3 (FMA everywhere) still
# gives every build the same bits.
set_source_files_properties(horizon_sweep.cpp sweep_radius.cpp sweep_walk_lanes.cpp
  sweep_radius_lanes.cpp PROPERTIES COMPILE_OPTIONS "-ffp-contract=off")
