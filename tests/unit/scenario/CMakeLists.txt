find_package(nlohmann_json 3 REQUIRED)
daisy_test(scenario_loader_test SOURCES loader_test.cpp LIBS daisy_scenario nlohmann_json::nlohmann_json LABELS unit)
target_compile_definitions(scenario_loader_test PRIVATE DAISY_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/deploy/scenarios")
daisy_test(scenario_truth_test SOURCES truth_test.cpp LIBS daisy_scenario LABELS unit)
