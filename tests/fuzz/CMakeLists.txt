# libFuzzer targets (clang: cmake -DCMAKE_CXX_COMPILER=clang++ -DTERRALUX_FUZZ=ON). Seeds in
# corpus/; tests/run.sh runs each briefly, bench by hand for longer:
#   build-fuzz/tests/fuzz/fuzz_raster -max_total_time=600 tests/fuzz/corpus/raster
add_executable(fuzz_request fuzz_request.cpp)
target_link_libraries(fuzz_request PRIVATE terralux_service)
target_link_options(fuzz_request PRIVATE -fsanitize=fuzzer)
add_executable(fuzz_edit fuzz_edit.cpp)
target_link_libraries(fuzz_edit PRIVATE terralux_service)
target_link_options(fuzz_edit PRIVATE -fsanitize=fuzzer)
add_executable(fuzz_raster fuzz_raster.cpp)
find_package(GDAL CONFIG REQUIRED)
target_link_libraries(fuzz_raster PRIVATE terralux_geo GDAL::GDAL)
target_link_options(fuzz_raster PRIVATE -fsanitize=fuzzer)
