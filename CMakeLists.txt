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
