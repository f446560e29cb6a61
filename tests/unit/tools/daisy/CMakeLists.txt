daisy_test(tools_daisy_shipped_scenarios_test SOURCES shipped_scenarios_test.cpp LIBS daisy_scenario LABELS unit)
target_compile_definitions(tools_daisy_shipped_scenarios_test PRIVATE DAISY_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/deploy/scenarios")

daisy_test(tools_daisy_core_test
  SOURCES command_line_test.cpp domain_lock_test.cpp launch_plan_test.cpp message_json_test.cpp metrics_test.cpp
          report_test.cpp supervisor_test.cpp health_check_test.cpp generate_test.cpp map_view_test.cpp
  LIBS daisy_tool_core
  LABELS unit)
target_compile_definitions(tools_daisy_core_test PRIVATE DAISY_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/deploy/scenarios")

daisy_test(tools_daisy_detect_test SOURCES detect_test.cpp LIBS daisy_tool_core LABELS unit)
target_compile_definitions(tools_daisy_detect_test PRIVATE DAISY_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/deploy/scenarios"
  DAISY_REAL_PHOTOS_DIR="${PROJECT_SOURCE_DIR}/tests/data/real-photos")
