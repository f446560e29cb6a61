# The sim, camera and feature services as real processes on loopback (DDS domain 119).
daisy_test(services_sim_camera_feature_test SOURCES sim_camera_feature_test.cpp
  LIBS daisy_transport daisy_scenario daisy_runtime LABELS integration TIMEOUT 180)
target_include_directories(services_sim_camera_feature_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/integration)
target_compile_definitions(services_sim_camera_feature_test PRIVATE
  DAISY_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/deploy/scenarios"
  DAISY_SIM="$<TARGET_FILE:daisy-sim>" DAISY_CAMERA="$<TARGET_FILE:daisy-camera>"
  DAISY_FEATURE="$<TARGET_FILE:daisy-feature>")
add_dependencies(services_sim_camera_feature_test daisy-sim daisy-camera daisy-feature)
