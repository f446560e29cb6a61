# daisy-camera: one camera's images (synthetic, folder, video, device) and CameraInfo.
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs videoio)
add_library(daisy_camera_core STATIC camera_core.cpp)
target_include_directories(daisy_camera_core PUBLIC ${PROJECT_SOURCE_DIR}/services)
target_link_libraries(daisy_camera_core PUBLIC daisy_vision daisy_scenario daisy_localization_messages ${OpenCV_LIBS})
daisy_forbid_dds(daisy_camera_core)
target_compile_options(daisy_camera_core PRIVATE ${DAISY_WARNINGS})

add_executable(daisy-camera main.cpp camera_node.cpp)
target_link_libraries(daisy-camera PRIVATE daisy_camera_core daisy_runtime)
target_compile_options(daisy-camera PRIVATE ${DAISY_WARNINGS})
