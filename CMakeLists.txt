cmake_minimum_required(VERSION 3.25)
project(terralux VERSION 0.1.0 LANGUAGES CXX)

# terralux: tile-based terrain lighting (horizons, sun, sky, interreflection).
# Layout and conventions: docs/ and the design notes; one folder per part.

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(TERRALUX_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(TERRALUX_WERROR "Treat compiler warnings as errors" ON)
option(TERRALUX_BUILD_TESTS "Build the GoogleTest suites" ON)
option(TERRALUX_BUILD_BENCH "Build the Google Benchmark suites" ON)
option(TERRALUX_BUILD_TOOLS "Build terralux-bake (needs GDAL and OpenEXR)" ON)
option(TERRALUX_FUZZ "Build the libFuzzer targets (clang only; tests/fuzz)" OFF)

# Warnings apply to our targets only (through this interface library), not to generated code.
add_library(terralux_warnings INTERFACE)
target_compile_options(terralux_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow)
if(TERRALUX_WERROR)
  target_compile_options(terralux_warnings INTERFACE -Werror)
endif()

if(TERRALUX_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

if(TERRALUX_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

# Optimise the numeric kernels even in RelWithDebInfo (-O3 helps the loops). -g1 keeps line
# tables (stack traces name file and line) and compiles faster than -g: 11.2 against 15.1 s
# for tests/service/service_test.cpp. The sanitizer build takes -O2 -g1: with ASan,
# tile_service.cpp compiles in 31.6 s against 50.7 s at -O3 -g, which CI's two builds feel.
if(TERRALUX_SANITIZE)
  set(CMAKE_CXX_FLAGS_RELWITHDEBINFO "-O2 -g1 -DNDEBUG")
else()
  set(CMAKE_CXX_FLAGS_RELWITHDEBINFO "-O3 -g1 -DNDEBUG")
endif()
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")

find_package(Threads REQUIRED)

add_subdirectory(common)
add_subdirectory(proto)
add_subdirectory(server)
if(TERRALUX_BUILD_TOOLS)
  add_subdirectory(client)
endif()

# Installed for other projects: the libraries (static), their headers under include/terralux/,
# the proto, the programs, and a CMake package (find_package(terralux CONFIG), targets
# terralux::engine, ::geo, ::service, ::proto, ::client, ::common).
if(TERRALUX_BUILD_TOOLS)
  include(GNUInstallDirs)
  include(CMakePackageConfigHelpers)
  configure_file(deploy/cmake/version.h.in ${PROJECT_BINARY_DIR}/terralux/version.h @ONLY)
  foreach(part engine geo service proto client common warnings)
    set_target_properties(terralux_${part} PROPERTIES EXPORT_NAME ${part})
  endforeach()
  install(TARGETS terralux_engine terralux_geo terralux_service terralux_proto terralux_client
                  terralux_common terralux_warnings
          EXPORT terraluxTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
          LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
  set(headers ${CMAKE_INSTALL_INCLUDEDIR}/terralux)
  install(DIRECTORY server/engine server/geo server/service DESTINATION ${headers}
          FILES_MATCHING PATTERN "*.h" PATTERN "gdal_util.h" EXCLUDE)
  install(DIRECTORY common/ client/lib/ DESTINATION ${headers} FILES_MATCHING PATTERN "*.h")
  install(FILES ${PROJECT_BINARY_DIR}/terralux/version.h DESTINATION ${headers})
  install(DIRECTORY ${PROJECT_BINARY_DIR}/proto/terralux/v1/ DESTINATION ${headers}/v1
          FILES_MATCHING PATTERN "*.pb.h")
  install(FILES proto/terralux/v1/defaults.h proto/terralux/v1/terralux.proto
          DESTINATION ${headers}/v1)
  install(EXPORT terraluxTargets NAMESPACE terralux::
          DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/terralux)
  configure_package_config_file(deploy/cmake/terraluxConfig.cmake.in
    ${PROJECT_BINARY_DIR}/terraluxConfig.cmake
    INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/terralux)
  write_basic_package_version_file(${PROJECT_BINARY_DIR}/terraluxConfigVersion.cmake
    COMPATIBILITY SameMinorVersion)
  install(FILES ${PROJECT_BINARY_DIR}/terraluxConfig.cmake
          ${PROJECT_BINARY_DIR}/terraluxConfigVersion.cmake
          DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/terralux)
  # pkg-config, relocatable (its prefix is found from where the .pc file lies).
  configure_file(deploy/cmake/terralux.pc.in ${PROJECT_BINARY_DIR}/terralux.pc @ONLY)
  install(FILES ${PROJECT_BINARY_DIR}/terralux.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)

  # cpack -G DEB: one package with the programs and the development files, under /usr.
  set(CPACK_GENERATOR DEB)
  set(CPACK_PACKAGE_NAME terralux)
  set(CPACK_PACKAGE_CONTACT "terralux developers")
  set(CPACK_PACKAGE_DESCRIPTION_SUMMARY
      "terrain lighting service: horizons, sun, sky and interreflection over gRPC")
  set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
  set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
  # Debian 12's runtime libraries of every program; the -dev packages for building against it.
  set(CPACK_DEBIAN_PACKAGE_DEPENDS "libgrpc++1.51, libprotobuf32, libgdal32, libopenexr-3-1-30, \
libgeographiclib23, liberfa1, libhiredis0.14, libglfw3, libepoxy0, libegl1, libpng16-16")
  set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "libgrpc++-dev, libprotobuf-dev, libgdal-dev, \
libopenexr-dev, libgeographiclib-dev, liberfa-dev, libhiredis-dev")
  include(CPack)
endif()

# The reference renderer (tests/reference), shared by the tests and the benchmarks.
if(TERRALUX_BUILD_TESTS OR TERRALUX_BUILD_BENCH)
  add_subdirectory(tests/reference)
endif()
if(TERRALUX_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(TERRALUX_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(TERRALUX_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
