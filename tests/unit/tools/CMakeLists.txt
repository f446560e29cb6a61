add_test(NAME tools_scenario_check_test
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/scenario_check_test.sh $<TARGET_FILE:daisy-scenario-check>
                 ${PROJECT_SOURCE_DIR}/deploy/scenarios)
set_tests_properties(tools_scenario_check_test PROPERTIES LABELS unit TIMEOUT 60)

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/daisy/CMakeLists.txt)
  add_subdirectory(daisy)
endif()
