# `daisy health` against real services on loopback. DDS domains 170-171.
add_test(NAME integration_daisy_health
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/daisy_health_test.sh ${CMAKE_BINARY_DIR}/bin
                 ${PROJECT_SOURCE_DIR}/deploy/scenarios/greenhouse-aisle.json)
set_tests_properties(integration_daisy_health PROPERTIES LABELS integration TIMEOUT 120)
