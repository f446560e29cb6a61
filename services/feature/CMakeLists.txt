# daisy-feature: targets detected in one camera's images.
add_library(daisy_feature_core STATIC feature_core.cpp)
target_include_directories(daisy_feature_core PUBLIC ${PROJECT_SOURCE_DIR}/services)
target_link_libraries(daisy_feature_core PUBLIC daisy_vision daisy_localization daisy_detection_message)
daisy_forbid_dds(daisy_feature_core)
target_compile_options(daisy_feature_core PRIVATE ${DAISY_WARNINGS})

add_executable(daisy-feature main.cpp feature_node.cpp)
target_link_libraries(daisy-feature PRIVATE daisy_feature_core daisy_runtime)
target_compile_options(daisy-feature PRIVATE ${DAISY_WARNINGS})
