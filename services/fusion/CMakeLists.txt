# daisy-fusion: per vehicle, the greenhouse paper's seed method and daisy's rig estimator, and the
# daisy-chaining of new targets into the vehicle's target map; for a mothership, the UAV paper's
# regulation errors of its drones.
# The cores (no DDS) are libraries of their own: their tests and the accuracy test run them in-process.
add_library(daisy_fusion_core fusion_core.cpp instant_sync.cpp)
target_include_directories(daisy_fusion_core PUBLIC ${PROJECT_SOURCE_DIR}/services)
target_link_libraries(daisy_fusion_core PUBLIC daisy_localization)
target_compile_options(daisy_fusion_core PRIVATE ${DAISY_WARNINGS})
daisy_forbid_dds(daisy_fusion_core)

add_library(daisy_uav_core uav_core.cpp)
target_include_directories(daisy_uav_core PUBLIC ${PROJECT_SOURCE_DIR}/services)
target_link_libraries(daisy_uav_core PUBLIC daisy_localization)
target_compile_options(daisy_uav_core PRIVATE ${DAISY_WARNINGS})
daisy_forbid_dds(daisy_uav_core)

add_executable(daisy-fusion main.cpp fusion_node.cpp uav_node.cpp)
target_link_libraries(daisy-fusion PRIVATE daisy_fusion_core daisy_uav_core daisy_runtime)
target_compile_options(daisy-fusion PRIVATE ${DAISY_WARNINGS})
