# daisy-homography: per frame and target, the greenhouse paper's homographies against the target's
# reference view, every decomposition candidate and the chosen one; for a mothership, per drone the UAV
# paper's homographies against the reference object and the goal.
# The cores (no DDS) are libraries of their own: their tests and the fusion's accuracy test run them in-process.
add_library(daisy_homography_core homography_core.cpp)
target_include_directories(daisy_homography_core PUBLIC ${PROJECT_SOURCE_DIR}/services)
target_link_libraries(daisy_homography_core PUBLIC daisy_localization)
target_compile_options(daisy_homography_core PRIVATE ${DAISY_WARNINGS})
daisy_forbid_dds(daisy_homography_core)

find_package(nlohmann_json 3 REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgcodecs)
# The mothership's goal (the a-priori image, detected once) and the UAV homographies.
add_library(daisy_uav_homography_core uav_goal.cpp uav_homography_core.cpp)
target_include_directories(daisy_uav_homography_core PUBLIC ${PROJECT_SOURCE_DIR}/services)
target_link_libraries(daisy_uav_homography_core PUBLIC daisy_localization daisy_vision daisy_detection_message
  PRIVATE nlohmann_json::nlohmann_json)
target_compile_options(daisy_uav_homography_core PRIVATE ${DAISY_WARNINGS})
daisy_forbid_dds(daisy_uav_homography_core)

add_library(daisy_homography_node homography_node.cpp uav_homography_node.cpp)
target_link_libraries(daisy_homography_node PUBLIC daisy_homography_core daisy_uav_homography_core daisy_runtime
  daisy_transport)
target_compile_options(daisy_homography_node PRIVATE ${DAISY_WARNINGS})

add_executable(daisy-homography main.cpp)
target_link_libraries(daisy-homography PRIVATE daisy_homography_node ${OpenCV_LIBS})
target_compile_options(daisy-homography PRIVATE ${DAISY_WARNINGS})
