daisy_test(vision_renderer_test SOURCES renderer_test.cpp LIBS daisy_vision daisy_scenario LABELS unit)
target_compile_definitions(vision_renderer_test PRIVATE DAISY_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/deploy/scenarios")
daisy_test(vision_detector_apriltag_test SOURCES detector_apriltag_test.cpp LIBS daisy_vision LABELS unit)
daisy_test(vision_detector_apriltag_accuracy_test SOURCES detector_apriltag_accuracy_test.cpp LIBS daisy_vision LABELS accuracy TIMEOUT 900)
daisy_test(vision_detector_rectangle_test SOURCES detector_rectangle_test.cpp LIBS daisy_vision LABELS unit)
daisy_test(vision_detector_rectangle_accuracy_test SOURCES detector_rectangle_accuracy_test.cpp LIBS daisy_vision LABELS accuracy TIMEOUT 900)
daisy_test(vision_detector_corner_refinement_test SOURCES detector_corner_refinement_test.cpp LIBS daisy_vision LABELS unit)
daisy_test(vision_camera_effects_test SOURCES camera_effects_test.cpp LIBS daisy_vision LABELS unit)
if(NOT TARGET apriltag::apriltag)  # its config fails when loaded twice
  find_package(apriltag REQUIRED)
endif()
daisy_test(vision_real_photos_test SOURCES real_photos_test.cpp LIBS daisy_vision daisy_test_support_vision LABELS unit)
target_compile_definitions(vision_real_photos_test PRIVATE DAISY_REAL_PHOTOS_DIR="${PROJECT_SOURCE_DIR}/tests/data/real-photos")
# Not yet true (issue: real photographs): the shipped scenarios' corners are kinder than the photographs'.
daisy_test(vision_realism_test SOURCES realism_test.cpp LIBS daisy_vision daisy_scenario daisy_test_support_vision
  LABELS acceptance)
target_compile_definitions(vision_realism_test PRIVATE DAISY_REAL_PHOTOS_DIR="${PROJECT_SOURCE_DIR}/tests/data/real-photos"
  DAISY_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/deploy/scenarios")
daisy_test(vision_stream_detector_test SOURCES stream_detector_test.cpp LIBS daisy_vision LABELS unit)
