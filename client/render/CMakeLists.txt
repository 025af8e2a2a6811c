# terralux-view and its renderer: OpenGL through libepoxy, GLFW for windows, EGL headless.
find_package(PkgConfig REQUIRED)
pkg_check_modules(EPOXY REQUIRED IMPORTED_TARGET epoxy)
find_package(glfw3 REQUIRED)
find_package(PNG REQUIRED)
find_package(GDAL CONFIG REQUIRED)

add_library(terralux_render
  gl_context.cpp
  gl_program.cpp
  gpu_relight.cpp
  gpu_relight_shaders.cpp
  sky_states.cpp
  client_lighting.cpp
  palette.cpp
  terrain_mesh.cpp
  renderer.cpp
  tile_streamer.cpp
  png_writer.cpp
  colour_image.cpp
)
target_include_directories(terralux_render PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(terralux_render PUBLIC PkgConfig::EPOXY glfw terralux_client PNG::PNG
  PRIVATE GDAL::GDAL terralux_warnings)

# The client library and the API only: nothing from server/.
add_executable(terralux-view view_main.cpp)
target_link_libraries(terralux-view PRIVATE terralux_render terralux_warnings)
install(TARGETS terralux-view RUNTIME DESTINATION bin)
