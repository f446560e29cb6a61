# The build's own rules: cmake/DaisyDdsFree.cmake refuses a core that links a DDS library.
add_test(NAME cmake_dds_free_check_test COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/dds_free_check_test.sh ${PROJECT_SOURCE_DIR}/cmake)
set_tests_properties(cmake_dds_free_check_test PROPERTIES LABELS unit TIMEOUT 60)
