# The C++ client library: depends on the generated API only (and OpenEXR for images).
find_package(OpenEXR CONFIG REQUIRED)
add_library(terralux_client client.cpp connection.cpp lighting_names.cpp)
target_include_directories(terralux_client PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:include/terralux>)
target_link_libraries(terralux_client PUBLIC terralux_proto terralux_common OpenEXR::OpenEXR
  PRIVATE terralux_warnings)
