# The Monte Carlo reference renderer: the truth of bench/speed_accuracy and of the lightmap
# tests, checked against closed forms in path_tracer_test.cpp. Not part of the service.
add_library(terralux_path_tracer STATIC heightfield_ray.cpp path_tracer.cpp)
target_include_directories(terralux_path_tracer PUBLIC ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(terralux_path_tracer PUBLIC terralux_engine PRIVATE terralux_warnings)
