# `daisy demo` supervision with fake services (no real pipeline): normal end, a dying service,
# SIGINT and kill -9 of daisy. DDS domains 172-175.
add_test(NAME integration_daisy_demo_supervision
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/daisy_demo_test.sh $<TARGET_FILE:daisy>
                 ${PROJECT_SOURCE_DIR}/deploy/scenarios/greenhouse-aisle.json)
set_tests_properties(integration_daisy_demo_supervision PROPERTIES LABELS integration TIMEOUT 120)
