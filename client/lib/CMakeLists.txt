# Command-line options: standard library only, so that terralux-bake and terralux-server link
# them too without depending on the client (or the client on server/).
add_library(terralux_options options.cpp iso8601.cpp progress.cpp)
target_include_directories(terralux_options PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(terralux_options PRIVATE terralux_warnings)

# The C++ client library: depends on the generated API only (and OpenEXR for images).
find_package(OpenEXR CONFIG REQUIRED)
add_library(terralux_client client.cpp connection.cpp lighting_names.cpp)
target_include_directories(terralux_client PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(terralux_client PUBLIC terralux_proto terralux_options OpenEXR::OpenEXR
  PRIVATE terralux_warnings)
