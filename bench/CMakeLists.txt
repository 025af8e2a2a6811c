find_package(benchmark REQUIRED)
add_executable(engine_bench engine_bench.cpp)
target_link_libraries(engine_bench PRIVATE terralux_engine terralux_warnings benchmark::benchmark)

if(TERRALUX_BUILD_TOOLS)
  add_executable(service_bench service_bench.cpp)
  target_link_libraries(service_bench PRIVATE terralux_service terralux_client terralux_warnings
    benchmark::benchmark)
endif()

if(TERRALUX_BUILD_TOOLS)
  find_package(GDAL CONFIG REQUIRED)
  add_executable(raster_diff raster_diff.cpp)
  target_link_libraries(raster_diff PRIVATE GDAL::GDAL terralux_warnings)
endif()
