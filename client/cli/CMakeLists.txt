add_executable(terralux terralux.cpp)
target_link_libraries(terralux PRIVATE terralux_client terralux_warnings)
install(TARGETS terralux RUNTIME DESTINATION bin)
