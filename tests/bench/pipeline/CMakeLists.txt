# pipeline_stages_bench: the services' cores chained in one process (no DDS), the baseline of the
# pipeline benchmark (run.sh, bench.py); built with the other benchmarks.
if(NOT DAISY_BUILD_BENCHMARKS)
  return()
endif()
find_package(nlohmann_json 3 REQUIRED)
foreach(core sim camera feature homography fusion)
  if(NOT TARGET daisy_${core}_core)
    message(STATUS "pipeline_stages_bench: daisy_${core}_core missing; not built")
    return()
  endif()
endforeach()
add_executable(pipeline_stages_bench stages_bench.cpp)
target_link_libraries(pipeline_stages_bench PRIVATE daisy_sim_core daisy_camera_core daisy_feature_core
  daisy_homography_core daisy_fusion_core daisy_runtime nlohmann_json::nlohmann_json)
target_compile_options(pipeline_stages_bench PRIVATE ${DAISY_WARNINGS})
set_target_properties(pipeline_stages_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)

# mothership_stages_bench: the mothership's cores chained in one process, the baseline of its row.
foreach(core uav_homography uav servo)
  if(NOT TARGET daisy_${core}_core)
    message(STATUS "mothership_stages_bench: daisy_${core}_core missing; not built")
    return()
  endif()
endforeach()
add_executable(mothership_stages_bench mothership_stages_bench.cpp)
target_link_libraries(mothership_stages_bench PRIVATE daisy_sim_core daisy_camera_core daisy_feature_core
  daisy_homography_node daisy_uav_core daisy_servo_core daisy_runtime nlohmann_json::nlohmann_json)
target_compile_options(mothership_stages_bench PRIVATE ${DAISY_WARNINGS})
set_target_properties(mothership_stages_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
