# The fleet map at scale (make bench -> run.sh -> BUILD_DIR/bench/map.json).
if(NOT DAISY_BUILD_BENCHMARKS)
  return()
endif()
add_executable(bench_map bench_map.cpp)
target_link_libraries(bench_map PRIVATE daisy_mapping daisy_localization_messages daisy_transport)
target_compile_options(bench_map PRIVATE ${DAISY_WARNINGS})
set_target_properties(bench_map PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench-bin)
