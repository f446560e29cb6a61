# bench_vision: detector and renderer benchmarks (Google Benchmark); run by run.sh from `make bench`.
if(NOT DAISY_BUILD_BENCHMARKS)
  return()
endif()
find_package(benchmark REQUIRED)
add_executable(bench_vision
  detector_bench.cpp
  render_bench.cpp
)
target_link_libraries(bench_vision PRIVATE daisy_vision daisy_test_support_vision benchmark::benchmark_main)
target_compile_options(bench_vision PRIVATE ${DAISY_WARNINGS})
target_compile_definitions(bench_vision PRIVATE DAISY_REAL_PHOTOS_DIR="${PROJECT_SOURCE_DIR}/tests/data/real-photos")
