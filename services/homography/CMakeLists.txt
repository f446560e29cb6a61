# daisy-homography: per frame and target, the greenhouse paper's homographies against the target's
# reference view, every decomposition candidate and the chosen one.
# The core (no DDS) is a library of its own: the fusion service's accuracy test runs it in-process.
add_library(daisy_homography_core homography_core.cpp)
target_include_directories(daisy_homography_core PUBLIC ${PROJECT_SOURCE_DIR}/services)
target_link_libraries(daisy_homography_core PUBLIC daisy_geometry daisy_scenario daisy_runtime)
target_compile_options(daisy_homography_core PRIVATE ${DAISY_WARNINGS})

add_library(daisy_homography_node homography_node.cpp)
target_link_libraries(daisy_homography_node PUBLIC daisy_homography_core daisy_runtime daisy_transport)
target_compile_options(daisy_homography_node PRIVATE ${DAISY_WARNINGS})

add_executable(daisy-homography main.cpp)
target_link_libraries(daisy-homography PRIVATE daisy_homography_node)
target_compile_options(daisy-homography PRIVATE ${DAISY_WARNINGS})
