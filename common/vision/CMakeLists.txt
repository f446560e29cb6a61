# OpenCV: target detection, corner refinement, undistortion, the synthetic renderer.
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs calib3d aruco)
find_package(apriltag REQUIRED)
add_library(daisy_vision
  detector.cpp
  corner_refinement.cpp
  apriltag_detector.cpp
  detector_evaluation.cpp
  rectangle_detector.cpp
  renderer.cpp
  render_background.cpp
  render_noise.cpp
  camera_effects.cpp
  tag_pose.cpp
  stream_detector.cpp
)
target_include_directories(daisy_vision PUBLIC ${PROJECT_SOURCE_DIR}/common ${OpenCV_INCLUDE_DIRS})
target_link_libraries(daisy_vision
  PUBLIC daisy_geometry daisy_scenario ${OpenCV_LIBS}
  PRIVATE apriltag::apriltag
)
target_compile_options(daisy_vision PRIVATE ${DAISY_WARNINGS})
