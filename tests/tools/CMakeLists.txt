find_package(GDAL CONFIG REQUIRED)
find_package(OpenEXR CONFIG REQUIRED)

add_executable(bake_tests bake_test.cpp bake_output_test.cpp bake_georef_test.cpp bake_lighting_test.cpp
  bake_void_fill_test.cpp)
target_link_libraries(bake_tests PRIVATE terralux_geo terralux_engine GDAL::GDAL OpenEXR::OpenEXR
  terralux_warnings GTest::gtest_main)
target_compile_definitions(bake_tests PRIVATE
  TERRALUX_BAKE="$<TARGET_FILE:terralux-bake>"
  TERRALUX_DEM_DIR="${TERRALUX_DEM_DIR}")
add_dependencies(bake_tests terralux-bake)
target_include_directories(bake_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests)
gtest_discover_tests(bake_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS tools)

add_test(NAME demo_end_to_end
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/demo_test.sh $<TARGET_FILE:terralux-server>
          $<TARGET_FILE:terralux>)
set_tests_properties(demo_end_to_end PROPERTIES LABELS tools TIMEOUT 120)

add_test(NAME python_client
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/python_client_test.sh $<TARGET_FILE:terralux-server>
          ${PROJECT_BINARY_DIR}/client/python ${PROJECT_SOURCE_DIR}/client/python/fetch_lightmap.py)
set_tests_properties(python_client PROPERTIES LABELS tools TIMEOUT 120)

# Under sanitizers tiles of 64, not 32: 64 tiles, the same paths, a quarter of the requests.
if(TERRALUX_SANITIZE)
  set(replicas_tile 64)
else()
  set(replicas_tile 32)
endif()
add_test(NAME replicas
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/replicas_test.sh $<TARGET_FILE:terralux-server>
          $<TARGET_FILE:terralux> ${replicas_tile})
set_tests_properties(replicas PROPERTIES LABELS tools TIMEOUT 180)

add_test(NAME bad_input
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/bad_input_test.sh $<TARGET_FILE:terralux-server>
          $<TARGET_FILE:terralux-bake> ${PROJECT_BINARY_DIR}/client/python)
set_tests_properties(bad_input PROPERTIES LABELS tools TIMEOUT 180)

# Under sanitizers the RSS is ASan's as much as the server's: printed, not asserted; and
# each client asks 2 x 2 tiles, not 4 x 4 (the same 32 streams at once, a quarter of the
# compute, which ASan slows 2 to 3 times).
if(TERRALUX_SANITIZE)
  set(load_rss_limit 0)
  set(load_side 2)
else()
  set(load_rss_limit 416)
  set(load_side 4)
endif()
add_test(NAME load_32_clients
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/load_test.sh $<TARGET_FILE:terralux-server>
          $<TARGET_FILE:terralux> $<TARGET_FILE:terralux-bake> ${load_rss_limit} ${load_side})
set_tests_properties(load_32_clients PROPERTIES LABELS tools TIMEOUT 600)

add_test(NAME security
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/security_test.sh $<TARGET_FILE:terralux-server>
          ${PROJECT_BINARY_DIR}/client/python)
set_tests_properties(security PROPERTIES LABELS tools TIMEOUT 120)

add_test(NAME deform
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/deform_test.sh $<TARGET_FILE:terralux-server>
          $<TARGET_FILE:terralux> $<TARGET_FILE:terralux-bake>)
set_tests_properties(deform PROPERTIES LABELS tools TIMEOUT 180)

add_test(NAME options
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/options_test.sh $<TARGET_FILE:terralux-bake>
          $<TARGET_FILE:terralux-server> $<TARGET_FILE:terralux> $<TARGET_FILE:terralux-view>)
set_tests_properties(options PROPERTIES LABELS tools TIMEOUT 120)

add_test(NAME hostile_requests
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/hostile_requests_test.sh $<TARGET_FILE:terralux-server>
          $<TARGET_FILE:terralux-bake> ${PROJECT_BINARY_DIR}/client/python)
set_tests_properties(hostile_requests PROPERTIES LABELS tools TIMEOUT 120)

add_test(NAME serve_at_once
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/serve_at_once_test.sh $<TARGET_FILE:terralux-server>
          ${PROJECT_BINARY_DIR}/client/python ${TERRALUX_DEM_DIR}/N44W072.hgt)
set_tests_properties(serve_at_once PROPERTIES LABELS tools TIMEOUT 60 SKIP_RETURN_CODE 77)

add_test(NAME startup_signals
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/startup_signal_test.sh $<TARGET_FILE:terralux-server>)
set_tests_properties(startup_signals PROPERTIES LABELS tools TIMEOUT 60)

add_test(NAME shutdown
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/shutdown_test.sh $<TARGET_FILE:terralux-server>
          ${PROJECT_BINARY_DIR}/client/python)
set_tests_properties(shutdown PROPERTIES LABELS tools TIMEOUT 120)

add_test(NAME client_tls
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/client_tls_test.sh $<TARGET_FILE:terralux-server>
          $<TARGET_FILE:terralux> $<TARGET_FILE:terralux-view>)
set_tests_properties(client_tls PROPERTIES LABELS tools TIMEOUT 120)

add_test(NAME progress_lines
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/progress_test.sh $<TARGET_FILE:terralux-server>
          $<TARGET_FILE:terralux>)
set_tests_properties(progress_lines PROPERTIES LABELS tools TIMEOUT 120)

add_test(NAME vsicurl_terrain
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/vsicurl_test.sh $<TARGET_FILE:terralux-server>
          $<TARGET_FILE:terralux> ${TERRALUX_DEM_DIR})
set_tests_properties(vsicurl_terrain PROPERTIES LABELS tools TIMEOUT 180 SKIP_RETURN_CODE 77)

# Replicas share work through Redis (skipped where redis-server is not installed).
add_test(NAME replicas_redis
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/replicas_redis_test.sh $<TARGET_FILE:terralux-server>
          $<TARGET_FILE:terralux> $<TARGET_FILE:terralux-bake>)
set_tests_properties(replicas_redis PROPERTIES LABELS tools TIMEOUT 120 SKIP_RETURN_CODE 77)

# Descriptors exhausted by silent connections, then freed: the server accepts again.
add_test(NAME descriptors
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/descriptors_test.sh $<TARGET_FILE:terralux-server>
          ${PROJECT_BINARY_DIR}/client/python)
set_tests_properties(descriptors PROPERTIES LABELS tools TIMEOUT 60)

# A remote terrain whose store hangs beside a local one: the local one is served at once.
add_test(NAME hung_store
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/hung_store_test.sh $<TARGET_FILE:terralux-server>
          $<TARGET_FILE:terralux-bake> ${PROJECT_BINARY_DIR}/client/python)
set_tests_properties(hung_store PROPERTIES LABELS tools TIMEOUT 90)

# A FIFO, a device link, a folder and a truncated file in --cache-dir: recomputed, never waited on.
add_test(NAME cache_special_files
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cache_files_test.sh $<TARGET_FILE:terralux-server>
          $<TARGET_FILE:terralux>)
set_tests_properties(cache_special_files PROPERTIES LABELS tools TIMEOUT 120)

# The clients when their server, a replica or the disk fails: bounded, saying so, nothing left.
if(TARGET terralux-view)
  add_test(NAME client_failures
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/client_failures_test.sh $<TARGET_FILE:terralux-server>
            $<TARGET_FILE:terralux> $<TARGET_FILE:terralux-view>)
  set_tests_properties(client_failures PROPERTIES LABELS tools TIMEOUT 90)
endif()

# The installed package, used by a project outside the tree (examples/integration-test). Not
# under sanitizers or the fuzzer: the installed libraries would need their flags.
if(NOT TERRALUX_SANITIZE AND NOT TERRALUX_FUZZ)
  add_test(NAME installed_package
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/installed_package_test.sh ${PROJECT_BINARY_DIR}
            ${PROJECT_SOURCE_DIR})
  set_tests_properties(installed_package PROPERTIES LABELS tools TIMEOUT 300)
  add_test(NAME debian_package
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/debian_package_test.sh ${PROJECT_BINARY_DIR}
            ${PROJECT_SOURCE_DIR})
  set_tests_properties(debian_package PROPERTIES LABELS tools TIMEOUT 300)
endif()
