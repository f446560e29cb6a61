daisy_test(vision_renderer_test SOURCES renderer_test.cpp LIBS daisy_vision daisy_scenario LABELS unit)
target_compile_definitions(vision_renderer_test PRIVATE DAISY_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/deploy/scenarios")
daisy_test(vision_detector_apriltag_test SOURCES detector_apriltag_test.cpp LIBS daisy_vision LABELS unit)
