# Homography service: its core against synthetic views (unit), and the process fed over DDS (integration).
daisy_test(homography_core_test SOURCES homography_core_test.cpp LIBS daisy_homography_core daisy_localization_messages
  LABELS unit TIMEOUT 60)
# The process over DDS (domains 121-123): Fast DDS, Cyclone DDS and mixed.
if(DAISY_WITH_FASTDDS AND DAISY_WITH_CYCLONEDDS)
  daisy_test(homography_process_test SOURCES homography_process_test.cpp
    LIBS daisy_homography_core daisy_runtime LABELS integration TIMEOUT 180)
  target_include_directories(homography_process_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/integration/transport)
  target_compile_definitions(homography_process_test PRIVATE DAISY_HOMOGRAPHY_BIN="$<TARGET_FILE:daisy-homography>")
  add_dependencies(homography_process_test daisy-homography)
endif()
# The shipped greenhouse aisle, whole run, both cameras (geometry only, no images).
daisy_test(homography_aisle_test SOURCES homography_aisle_test.cpp LIBS daisy_homography_core daisy_localization_messages
  LABELS unit TIMEOUT 120)
target_compile_definitions(homography_aisle_test PRIVATE
  DAISY_AISLE_SCENARIO="${PROJECT_SOURCE_DIR}/deploy/scenarios/greenhouse-aisle.json")
