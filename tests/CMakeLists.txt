find_package(GTest REQUIRED)
include(GoogleTest)

# Real DEMs live beside the repository; tests that need one skip, naming it, when it is absent,
# and fail in CI (CI set), which always has them (dem_path.h; $TERRALUX_DEM_DIR overrides).
set(TERRALUX_DEM_DIR "${PROJECT_SOURCE_DIR}/../shared/data/dem" CACHE PATH
    "Folder of the real DEMs used by tests and benchmarks")

add_executable(engine_tests
  engine/math_test.cpp
  engine/heightfield_test.cpp
  engine/executor_test.cpp
  engine/horizon_test.cpp
  engine/horizon_accuracy_test.cpp
  engine/far_field_test.cpp
  engine/terrain_edit_test.cpp
  engine/adaptive_test.cpp
  engine/sun_test.cpp
  engine/sky_test.cpp
  engine/sky_sums_test.cpp
  engine/lightmap_test.cpp
  engine/relight_test.cpp
  engine/window_lighting_test.cpp
  engine/terrain_generator_test.cpp
  engine/azimuth_offset_test.cpp
  engine/east_west_wrap_test.cpp
  engine/bilinear_horizon_test.cpp
  engine/sun_horizon_test.cpp
)
target_link_libraries(engine_tests PRIVATE terralux_engine terralux_warnings GTest::gtest_main)
target_include_directories(engine_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
gtest_discover_tests(engine_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS engine)

# The reference renderer against closed forms, then the engine's lightmap against it.
add_executable(path_tracer_tests reference/path_tracer_test.cpp)
target_link_libraries(path_tracer_tests PRIVATE terralux_path_tracer terralux_warnings
  GTest::gtest_main)
target_include_directories(path_tracer_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
gtest_discover_tests(path_tracer_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS engine)

if(TERRALUX_BUILD_TOOLS)
  add_subdirectory(tools)
  find_package(GDAL CONFIG REQUIRED)
  list(APPEND CMAKE_MODULE_PATH /usr/share/cmake/geographiclib)
  find_package(GeographicLib REQUIRED)
  add_executable(geo_tests geo/sun_position_test.cpp geo/real_dem_test.cpp
    geo/raster_source_test.cpp geo/true_azimuth_test.cpp
    geo/latitude_strips_test.cpp geo/sweep_kernels_test.cpp geo/sweep_radius_test.cpp
    geo/relight_real_dem_test.cpp geo/geodesic_far_field_test.cpp geo/void_fill_test.cpp)
  target_link_libraries(geo_tests PRIVATE terralux_geo GDAL::GDAL ${GeographicLib_LIBRARIES}
    terralux_warnings GTest::gtest_main)
  target_compile_definitions(geo_tests PRIVATE TERRALUX_DEM_DIR="${TERRALUX_DEM_DIR}")
  target_include_directories(geo_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  gtest_discover_tests(geo_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS geo)
  add_executable(stability_tests stability/stability_test.cpp)
  target_link_libraries(stability_tests PRIVATE terralux_geo GDAL::GDAL
    ${GeographicLib_LIBRARIES} terralux_warnings GTest::gtest_main)
  gtest_discover_tests(stability_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS stability)
  add_executable(service_tests service/service_test.cpp service/windowed_terrain_test.cpp
    service/deform_test.cpp service/adaptive_service_test.cpp
    service/writer_first_mutex_test.cpp service/request_mapping_test.cpp
    service/hardening_test.cpp service/budget_test.cpp service/flood_test.cpp
    service/sky_table_test.cpp service/true_azimuth_tile_test.cpp
    service/horizon_method_test.cpp service/tile_margin_test.cpp
    service/tile_request_test.cpp service/byte_budget_cache_test.cpp
    service/horizon_stream_test.cpp service/globe_seam_test.cpp
    service/windowed_globe_test.cpp service/geodesic_tile_test.cpp
    service/shared_horizons_test.cpp service/redis_leases_test.cpp
    service/sun_own_horizon_test.cpp service/mosaic_test.cpp service/resource_limits_test.cpp
    service/georef_tile_test.cpp
    service/cache_key_test.cpp service/terrain_loads_test.cpp
    service/voids_test.cpp service/void_fill_service_test.cpp
    service/change_feed_test.cpp service/embedded_server_test.cpp)
  target_link_libraries(service_tests PRIVATE terralux_service terralux_client GDAL::GDAL terralux_warnings
    GTest::gtest_main)
  target_include_directories(service_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  gtest_discover_tests(service_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS service)
  # A large raster serves at once (real DEMs, so an executable of its own).
  add_executable(serve_at_once_tests service/serve_at_once_test.cpp)
  target_link_libraries(serve_at_once_tests PRIVATE terralux_service GDAL::GDAL terralux_warnings
    GTest::gtest_main)
  target_include_directories(serve_at_once_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(serve_at_once_tests PRIVATE TERRALUX_DEM_DIR="${TERRALUX_DEM_DIR}")
  gtest_discover_tests(serve_at_once_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS service)
endif()

# Render tests: headless EGL (Mesa llvmpipe in CI).
if(TARGET terralux_render)
  add_executable(render_tests render/render_test.cpp render/scene_render_test.cpp
    render/colour_image_test.cpp render/sky_states_test.cpp render/tile_selection_test.cpp)
  target_link_libraries(render_tests PRIVATE terralux_render terralux_engine GDAL::GDAL
    terralux_warnings GTest::gtest_main)
  gtest_discover_tests(render_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS render)
  if(TARGET terralux_service)
    # The GPU relight against an in-process server's lightmaps (the test, not the renderer,
    # links the service).
    add_executable(gpu_relight_tests render/gpu_relight_test.cpp)
    target_link_libraries(gpu_relight_tests PRIVATE terralux_render terralux_service
      terralux_warnings GTest::gtest_main)
    target_include_directories(gpu_relight_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
    target_compile_definitions(gpu_relight_tests PRIVATE TERRALUX_DEM_DIR="${TERRALUX_DEM_DIR}")
    gtest_discover_tests(gpu_relight_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS render)
  endif()
  add_test(NAME terralux_view
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/render/view_test.sh $<TARGET_FILE:terralux-server>
            $<TARGET_FILE:terralux-view> ${CMAKE_CURRENT_SOURCE_DIR}/tools/start_server.sh)
  set_tests_properties(terralux_view PROPERTIES LABELS render TIMEOUT 180)
  add_test(NAME terralux_view_refusal
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/render/view_refusal_test.sh
            $<TARGET_FILE:terralux-server> $<TARGET_FILE:terralux-view>
            ${CMAKE_CURRENT_SOURCE_DIR}/tools/start_server.sh)
  set_tests_properties(terralux_view_refusal PROPERTIES LABELS render TIMEOUT 120)
  add_test(NAME terralux_view_gpu_relight
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/render/view_gpu_relight_test.sh
            $<TARGET_FILE:terralux-server> $<TARGET_FILE:terralux-view>
            ${CMAKE_CURRENT_SOURCE_DIR}/tools/start_server.sh)
  set_tests_properties(terralux_view_gpu_relight PROPERTIES LABELS render TIMEOUT 180)
  add_test(NAME terralux_view_voids
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/render/view_voids_test.sh
            $<TARGET_FILE:terralux-server> $<TARGET_FILE:terralux-view> ${TERRALUX_DEM_DIR})
  set_tests_properties(terralux_view_voids PROPERTIES LABELS render TIMEOUT 600
                       SKIP_RETURN_CODE 77)
endif()

# The folders' layers, from the #include lines: common/ below all, nothing in server/ from client/.
add_test(NAME layers
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/layers_test.py ${PROJECT_SOURCE_DIR})
set_tests_properties(layers PROPERTIES LABELS deploy TIMEOUT 60)

# The deployment files: YAML parses and the manifests hold together (python3-yaml).
add_test(NAME deploy_manifests
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/deploy/validate_deploy.py ${PROJECT_SOURCE_DIR})
set_tests_properties(deploy_manifests PROPERTIES LABELS deploy TIMEOUT 60)
