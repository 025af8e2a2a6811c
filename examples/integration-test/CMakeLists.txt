# A project of your own that tests against terralux: it finds the installed package and starts
# a terralux server inside its GoogleTest suite (no process, no socket).
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=/where/terralux/is/installed && cmake --build build
#   ctest --test-dir build
cmake_minimum_required(VERSION 3.25)
project(terralux_integration_example LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(terralux 0.1 CONFIG REQUIRED)
find_package(GTest REQUIRED)

add_executable(lighting_test lighting_test.cpp)
target_link_libraries(lighting_test PRIVATE terralux::service terralux::client GTest::gtest_main)
enable_testing()
include(GoogleTest)
gtest_discover_tests(lighting_test)
