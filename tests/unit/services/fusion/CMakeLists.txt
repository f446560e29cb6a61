daisy_test(services_fusion_core_test SOURCES fusion_core_test.cpp LIBS daisy_fusion_core daisy_homography_core daisy_localization_messages LABELS unit)
target_compile_definitions(services_fusion_core_test PRIVATE DAISY_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
daisy_test(services_fusion_accuracy_test SOURCES fusion_accuracy_test.cpp
  LIBS daisy_fusion_core daisy_homography_core daisy_detection_message daisy_localization_messages LABELS integration
  TIMEOUT 1800)
target_compile_definitions(services_fusion_accuracy_test PRIVATE DAISY_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
set_tests_properties(services_fusion_accuracy_test PROPERTIES ENVIRONMENT DAISY_ACCURACY_PRIMARIES=rig)
# The seed method as primary on the realistic aisle: not yet within the bounds (`make test-acceptance`).
add_test(NAME services_fusion_accuracy_seed_primary COMMAND services_fusion_accuracy_test --gtest_color=no)
set_tests_properties(services_fusion_accuracy_seed_primary PROPERTIES LABELS acceptance TIMEOUT 1800
  ENVIRONMENT DAISY_ACCURACY_PRIMARIES=seed)
daisy_test(services_fusion_node_test SOURCES fusion_node_test.cpp
  LIBS daisy_fusion_core daisy_mapping daisy_transport daisy_runtime LABELS integration TIMEOUT 120)
target_include_directories(services_fusion_node_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/integration)
target_compile_definitions(services_fusion_node_test PRIVATE DAISY_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  DAISY_FUSION="$<TARGET_FILE:daisy-fusion>")
add_dependencies(services_fusion_node_test daisy-fusion)
daisy_test(services_uav_core_test SOURCES uav_core_test.cpp LIBS daisy_uav_core daisy_uav_homography_core
  daisy_localization_messages LABELS unit)
target_compile_definitions(services_uav_core_test PRIVATE DAISY_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# The mothership's homography, fusion and servo services as processes (DDS domains 210-212).
daisy_test(services_uav_process_test SOURCES uav_process_test.cpp LIBS daisy_uav_homography_core daisy_runtime
  LABELS integration TIMEOUT 180)
target_include_directories(services_uav_process_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/integration)
target_compile_definitions(services_uav_process_test PRIVATE DAISY_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  DAISY_HOMOGRAPHY="$<TARGET_FILE:daisy-homography>" DAISY_FUSION="$<TARGET_FILE:daisy-fusion>"
  DAISY_SERVO="$<TARGET_FILE:daisy-servo>")
add_dependencies(services_uav_process_test daisy-homography daisy-fusion daisy-servo)
# Generated layouts (scenario/generator.hpp) in-process, with the bounds of "no wrong pose goes out":
# 10 aisle and 3 fleet seeds (label integration; fleets take about 150 s each with the full-resolution
# search their small tags need); 10 mothership seeds (label acceptance: they do not hold
# yet, `make test-acceptance`); 200 aisle seeds (label long, `make test-long`).
daisy_test(services_generated_scenarios_test SOURCES generated_scenarios_test.cpp
  LIBS daisy_fusion_core daisy_homography_core daisy_uav_core daisy_uav_homography_core daisy_servo_core daisy_sim_core
       daisy_detection_message daisy_localization_messages LABELS integration TIMEOUT 1800)
target_compile_definitions(services_generated_scenarios_test PRIVATE DAISY_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
set_tests_properties(services_generated_scenarios_test PROPERTIES ENVIRONMENT GTEST_FILTER=*Aisles*)
# Loop closure on generated long aisles (30 tags, one surveyed), each played without and with it: seeds
# 1-2 (about 2 minutes), 1-20 under the long label.
daisy_test(services_loop_closure_replay_test SOURCES loop_closure_replay_test.cpp
  LIBS daisy_fusion_core daisy_homography_core daisy_sim_core daisy_detection_message daisy_localization_messages
  LABELS integration TIMEOUT 1800)
target_compile_definitions(services_loop_closure_replay_test PRIVATE DAISY_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_test(NAME services_loop_closure_replay_long COMMAND services_loop_closure_replay_test --gtest_color=no)
set_tests_properties(services_loop_closure_replay_long PROPERTIES TIMEOUT 36000 LABELS long
  ENVIRONMENT DAISY_LOOP_SEEDS=1-20)
# A stretch of aisle without targets, with and without wheel odometry (about 2 minutes).
daisy_test(services_dropout_replay_test SOURCES dropout_replay_test.cpp
  LIBS daisy_fusion_core daisy_homography_core daisy_sim_core daisy_detection_message daisy_localization_messages
  LABELS integration TIMEOUT 900)
target_compile_definitions(services_dropout_replay_test PRIVATE DAISY_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_test(NAME services_generated_fleets COMMAND services_generated_scenarios_test --gtest_color=no)
set_tests_properties(services_generated_fleets PROPERTIES TIMEOUT 3600 LABELS integration
  ENVIRONMENT "DAISY_GENERATED_SEEDS=1-3;GTEST_FILTER=*Fleets*")
add_test(NAME services_generated_fleets_long COMMAND services_generated_scenarios_test --gtest_color=no)
set_tests_properties(services_generated_fleets_long PROPERTIES TIMEOUT 36000 LABELS long
  ENVIRONMENT "DAISY_GENERATED_SEEDS=1-50;GTEST_FILTER=*Fleets*")
add_test(NAME services_generated_motherships COMMAND services_generated_scenarios_test --gtest_color=no)
set_tests_properties(services_generated_motherships PROPERTIES TIMEOUT 3600 LABELS acceptance
  ENVIRONMENT GTEST_FILTER=*Motherships*)
add_test(NAME services_generated_scenarios_long COMMAND services_generated_scenarios_test --gtest_color=no)
set_tests_properties(services_generated_scenarios_long PROPERTIES TIMEOUT 36000 LABELS long
  ENVIRONMENT "DAISY_GENERATED_SEEDS=1-200;GTEST_FILTER=*Aisles*")
