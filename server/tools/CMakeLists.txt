add_executable(terralux-bake terralux_bake.cpp bake_options.cpp bake_inputs.cpp)
target_include_directories(terralux-bake PRIVATE ${PROJECT_SOURCE_DIR}/server)
target_link_libraries(terralux-bake PRIVATE terralux_geo terralux_common terralux_warnings)
install(TARGETS terralux-bake RUNTIME DESTINATION bin)
