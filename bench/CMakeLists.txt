# Benchmarks that print figures (run/bench); built with the code, never run as tests.
add_executable(tidesph_io_bench io.cpp)
target_link_libraries(tidesph_io_bench PRIVATE tidesph_lib tidesph_warnings)
set_target_properties(tidesph_io_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

add_executable(tidesph_force_bench forces.cpp)
target_link_libraries(tidesph_force_bench PRIVATE tidesph_lib tidesph_warnings)
set_target_properties(tidesph_force_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
