daisy_test(services_sim_core_test SOURCES sim_core_test.cpp LIBS daisy_sim_core LABELS unit TIMEOUT 60)
target_compile_definitions(services_sim_core_test PRIVATE DAISY_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/deploy/scenarios")
