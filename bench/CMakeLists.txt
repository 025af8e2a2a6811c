find_package(benchmark REQUIRED)
add_executable(engine_bench engine_bench.cpp)
target_link_libraries(engine_bench PRIVATE terralux_engine terralux_warnings benchmark::benchmark)

if(TERRALUX_BUILD_TOOLS)
  add_executable(service_bench service_bench.cpp)
  target_link_libraries(service_bench PRIVATE terralux_service terralux_client terralux_warnings
    benchmark::benchmark)
  # The load generator of bench/service_load.sh (a client only: the server is the real one).
  add_executable(service_load service_load.cpp)
  target_link_libraries(service_load PRIVATE terralux_client terralux_warnings)
  # Never-read streams from many client addresses: the server's memory held and given back.
  add_executable(held_streams held_streams.cpp)
  target_link_libraries(held_streams PRIVATE terralux_proto terralux_warnings)
endif()

if(TERRALUX_BUILD_TOOLS)
  find_package(GDAL CONFIG REQUIRED)
  add_executable(raster_diff raster_diff.cpp)
  target_link_libraries(raster_diff PRIVATE GDAL::GDAL terralux_warnings)
endif()

# Agreement with GRASS r.horizon on the real DEM (ctest; skipped without GRASS, and without the
# DEM outside CI).
if(TERRALUX_BUILD_TOOLS AND TERRALUX_BUILD_TESTS)
  add_test(NAME grass_agreement
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/grass_agreement_test.sh
            $<TARGET_FILE:terralux-bake> $<TARGET_FILE:raster_diff> ${TERRALUX_DEM_DIR})
  set_tests_properties(grass_agreement PROPERTIES LABELS peers TIMEOUT 300 SKIP_RETURN_CODE 77)
endif()

if(TERRALUX_BUILD_TOOLS)
  # The lightmap scored against the path tracer (tests/reference), shared by two programs.
  add_library(terralux_lightmap_score STATIC lightmap_score.cpp)
  target_link_libraries(terralux_lightmap_score PUBLIC terralux_path_tracer
    PRIVATE terralux_warnings)
  # The chart's terrains, truth and statistics: its own configurations (speed_accuracy) and
  # the peers' outputs read back from files (peer_score) are scored by the same code.
  add_library(terralux_chart_truth STATIC chart_truth.cpp)
  target_link_libraries(terralux_chart_truth PUBLIC terralux_geo terralux_lightmap_score
    PRIVATE terralux_warnings)
  target_include_directories(terralux_chart_truth PRIVATE ${PROJECT_SOURCE_DIR}/tests)  # dem_path.h
  add_executable(speed_accuracy speed_accuracy.cpp)
  target_link_libraries(speed_accuracy PRIVATE terralux_chart_truth terralux_warnings)
  # The peers (GRASS, SAGA) and terralux-bake read back and scored as chart rows.
  find_package(GDAL CONFIG REQUIRED)
  add_executable(peer_score peer_score.cpp peer_import.cpp)
  target_link_libraries(peer_score PRIVATE terralux_chart_truth GDAL::GDAL terralux_warnings)
  # GRASS r.horizon's maps converted to our azimuths and radians, on an analytic plane
  # (ctest, a few seconds; skipped without GRASS).
  if(TERRALUX_BUILD_TESTS)
    add_test(NAME grass_conversion
      COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/grass_conversion_test.sh $<TARGET_FILE:peer_score>)
    set_tests_properties(grass_conversion PROPERTIES LABELS peers TIMEOUT 120
      SKIP_RETURN_CODE 77)
  endif()
  add_executable(lightmap_accuracy lightmap_accuracy.cpp)
  target_link_libraries(lightmap_accuracy PRIVATE terralux_geo terralux_lightmap_score
    terralux_warnings)
  target_include_directories(lightmap_accuracy PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  # The sweep's horizon error and its tail against the exact reference on the real DEMs.
  add_executable(horizon_tail horizon_tail.cpp)
  target_link_libraries(horizon_tail PRIVATE terralux_geo terralux_warnings)
  target_include_directories(horizon_tail PRIVATE ${PROJECT_SOURCE_DIR}/tests)
endif()

if(TERRALUX_BUILD_TOOLS)
  add_executable(adaptive_quality adaptive_quality.cpp)
  target_link_libraries(adaptive_quality PRIVATE terralux_geo terralux_warnings)
  target_include_directories(adaptive_quality PRIVATE ${PROJECT_SOURCE_DIR}/tests)  # dem_path.h
endif()

# The adaptive planner's estimate against the measured error on the two DEMs where it held
# least (ctest; without the DEMs skipped outside CI, failed in CI; too slow for the sanitizer
# build).
if(TERRALUX_BUILD_TOOLS AND TERRALUX_BUILD_TESTS AND NOT TERRALUX_SANITIZE)
  add_test(NAME adaptive_estimate
    COMMAND adaptive_quality ${TERRALUX_DEM_DIR} --check --tolerance 1 --tolerance 0.5
            --dem N44W072.hgt --dem N49W123.tif)
  set_tests_properties(adaptive_estimate PROPERTIES LABELS accuracy TIMEOUT 300
    SKIP_REGULAR_EXPRESSION "skipped:")
endif()

# The default lightmap (16 directions, neighbourhood bounce, the sun's own horizon) within the
# 2 % relative RMS target against the path tracer on four real DEMs: N46E008 and N49W123, the
# steepest, miss it with the sun's horizon interpolated (docs/speed-accuracy.md has all six).
# 256 rays a texel (truth noise 0.3 %), every 4th texel. Too slow for the sanitizer build;
# skipped without the DEMs outside CI.
if(TERRALUX_BUILD_TOOLS AND TERRALUX_BUILD_TESTS AND NOT TERRALUX_SANITIZE)
  add_test(NAME lightmap_target
    COMMAND lightmap_accuracy ${TERRALUX_DEM_DIR} --check 0.02 --samples 256 --stride 4
            --dem bigtujunga_utm11_30m.tif --dem svalbard_longyearbyen_20m.tif
            --dem N46E008.tif --dem N49W123.tif)
  set_tests_properties(lightmap_target PROPERTIES LABELS accuracy TIMEOUT 300
    SKIP_REGULAR_EXPRESSION "skipped:")
endif()

# The sweep's horizon tail within its targets (p95 <= 0.1, p99 <= 0.25 degrees at 16
# directions against the exact reference) on the two steepest DEMs, the only ones that missed
# them with an 8-step march (docs/accuracy-and-speed.md has all six): 512^2 crops, every 6th
# interior texel and every border texel. Too slow for the sanitizer build; skipped without
# the DEMs outside CI.
if(TERRALUX_BUILD_TOOLS AND TERRALUX_BUILD_TESTS AND NOT TERRALUX_SANITIZE)
  add_test(NAME horizon_tail_target
    COMMAND horizon_tail ${TERRALUX_DEM_DIR} --check 0.1,0.25 --stride 6
            --dem N46E008.tif --dem N49W123.tif)
  set_tests_properties(horizon_tail_target PROPERTIES LABELS accuracy TIMEOUT 300
    SKIP_REGULAR_EXPRESSION "skipped:")
endif()

if(TERRALUX_BUILD_TOOLS)
  # Straight against geodesic far-field rays on geographic rasters (docs/accuracy-and-speed.md).
  list(APPEND CMAKE_MODULE_PATH /usr/share/cmake/geographiclib)
  find_package(GeographicLib REQUIRED)
  add_executable(far_field_geodesy far_field_geodesy.cpp)
  target_include_directories(far_field_geodesy PRIVATE ${GeographicLib_INCLUDE_DIRS}
    ${PROJECT_SOURCE_DIR}/tests)  # geodesic_scene.h
  target_link_libraries(far_field_geodesy PRIVATE terralux_geo ${GeographicLib_LIBRARIES}
    terralux_warnings)
endif()
