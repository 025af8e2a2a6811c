# terralux-view and its renderer: OpenGL through libepoxy, GLFW for windows, EGL headless.
find_package(PkgConfig REQUIRED)
pkg_check_modules(EPOXY REQUIRED IMPORTED_TARGET epoxy)
find_package(glfw3 REQUIRED)
find_package(PNG REQUIRED)

add_library(terralux_render
  gl_context.cpp
  palette.cpp
  terrain_mesh.cpp
  renderer.cpp
)
target_include_directories(terralux_render PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(terralux_render PUBLIC PkgConfig::EPOXY glfw terralux_client PNG::PNG
  PRIVATE terralux_warnings)
