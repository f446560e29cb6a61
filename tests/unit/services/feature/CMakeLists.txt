daisy_test(services_feature_core_test SOURCES feature_core_test.cpp LIBS daisy_feature_core LABELS unit TIMEOUT 120)
target_compile_definitions(services_feature_core_test PRIVATE DAISY_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/deploy/scenarios")
