# The target map: fusion of a target's observations, promotion rule, other sources, JSON persistence,
# the pose graph of loop closure (Ceres).
find_package(nlohmann_json 3 REQUIRED)
find_package(Ceres REQUIRED)
add_library(daisy_mapping
  map_record.cpp
  fused_map.cpp
  target_map.cpp
  map_file.cpp
  pose_graph.cpp
)
target_include_directories(daisy_mapping PUBLIC ${PROJECT_SOURCE_DIR}/common)
target_link_libraries(daisy_mapping PUBLIC daisy_geometry Eigen3::Eigen PRIVATE daisy_runtime_base nlohmann_json::nlohmann_json Ceres::ceres)
target_compile_options(daisy_mapping PRIVATE ${DAISY_WARNINGS})
daisy_forbid_dds(daisy_mapping)
