# The `daisy` command. daisy_tool_core holds the testable logic (options, launch plan, supervisor,
# domain lock, report, message JSON, detect; DDS-free, checked); demo.cpp, watch.cpp and inspect.cpp are the DDS adapters.
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

add_library(daisy_tool_core STATIC
  command_line.cpp
  detect.cpp
  domain_lock.cpp
  generate.cpp
  health_check.cpp
  launch_plan.cpp
  map_view.cpp
  message_json.cpp
  metrics.cpp
  report.cpp
  supervisor.cpp
)
target_include_directories(daisy_tool_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/common)
target_link_libraries(daisy_tool_core PUBLIC daisy_scenario daisy_localization daisy_vision daisy_runtime_base nlohmann_json::nlohmann_json
  CLI11::CLI11 Eigen3::Eigen)
target_compile_options(daisy_tool_core PRIVATE ${DAISY_WARNINGS})
daisy_forbid_dds(daisy_tool_core)

add_executable(daisy main.cpp demo.cpp inspect.cpp watch.cpp)
target_link_libraries(daisy PRIVATE daisy_tool_core daisy_runtime daisy_transport)
target_compile_definitions(daisy PRIVATE DAISY_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/deploy/scenarios")
target_compile_options(daisy PRIVATE ${DAISY_WARNINGS})
