# Scenario files (schema idl/scenario.proto), ground truth and camera_info files. Eigen, protobuf, yaml-cpp; no OpenCV.
find_package(Protobuf 3.21 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(yaml-cpp REQUIRED)

protobuf_generate_cpp(SCENARIO_PROTO_SRCS SCENARIO_PROTO_HDRS ${PROJECT_SOURCE_DIR}/idl/scenario.proto)
add_library(daisy_scenario_proto STATIC ${SCENARIO_PROTO_SRCS} ${SCENARIO_PROTO_HDRS})
target_include_directories(daisy_scenario_proto PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(daisy_scenario_proto PUBLIC protobuf::libprotobuf)
set_target_properties(daisy_scenario_proto PROPERTIES POSITION_INDEPENDENT_CODE ON)

add_library(daisy_scenario
  scenario.cpp
  loader.cpp
  truth.cpp
  generator.cpp
  camera_info.cpp
)
target_include_directories(daisy_scenario PUBLIC ${PROJECT_SOURCE_DIR}/common)
target_link_libraries(daisy_scenario PUBLIC daisy_geometry Eigen3::Eigen PRIVATE daisy_scenario_proto nlohmann_json::nlohmann_json yaml-cpp)
target_compile_options(daisy_scenario PRIVATE ${DAISY_WARNINGS})
daisy_forbid_dds(daisy_scenario)
