daisy_test(services_camera_core_test SOURCES camera_core_test.cpp LIBS daisy_camera_core daisy_sim_core LABELS unit TIMEOUT 120)
target_compile_definitions(services_camera_core_test PRIVATE DAISY_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/deploy/scenarios")
