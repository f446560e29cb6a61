# daisy-homography: per frame and target, the greenhouse paper's homographies against the target's
# reference view, every decomposition candidate and the chosen one; for a mothership, per drone the UAV
# paper's homographies against the reference object and the goal.
# The core (no DDS) is a library of its own: the fusion service's accuracy test runs it in-process.
add_library(daisy_homography_core homography_core.cpp)
target_include_directories(daisy_homography_core PUBLIC ${PROJECT_SOURCE_DIR}/services)
target_link_libraries(daisy_homography_core PUBLIC daisy_geometry daisy_scenario daisy_runtime)
target_compile_options(daisy_homography_core PRIVATE ${DAISY_WARNINGS})

find_package(nlohmann_json 3 REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgcodecs)
# The mothership's site and goal (the fusion service reads the site too) and the UAV homographies.
add_library(daisy_uav_homography_core uav_site.cpp uav_goal.cpp uav_homography_core.cpp)
target_include_directories(daisy_uav_homography_core PUBLIC ${PROJECT_SOURCE_DIR}/services)
target_link_libraries(daisy_uav_homography_core PUBLIC daisy_geometry daisy_scenario daisy_vision daisy_feature_core
  daisy_runtime PRIVATE nlohmann_json::nlohmann_json)
target_compile_options(daisy_uav_homography_core PRIVATE ${DAISY_WARNINGS})

add_library(daisy_homography_node homography_node.cpp uav_homography_node.cpp)
target_link_libraries(daisy_homography_node PUBLIC daisy_homography_core daisy_uav_homography_core daisy_runtime
  daisy_transport)
target_compile_options(daisy_homography_node PRIVATE ${DAISY_WARNINGS})

add_executable(daisy-homography main.cpp)
target_link_libraries(daisy-homography PRIVATE daisy_homography_node ${OpenCV_LIBS})
target_compile_options(daisy-homography PRIVATE ${DAISY_WARNINGS})
