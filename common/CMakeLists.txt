# The bottom layer, shared by the server, terralux-bake and the clients: command-line options,
# ISO 8601 times and progress lines. Standard library only, so that every program links it
# without depending on another's part.
add_library(terralux_common options.cpp iso8601.cpp progress.cpp)
# Clients include its headers by name ("options.h"); the server names the layer
# ("common/options.h"), so that what it stands on shows in every include.
target_include_directories(terralux_common PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}> $<INSTALL_INTERFACE:include/terralux>)
target_link_libraries(terralux_common PRIVATE terralux_warnings)
