# Eigen only: no OpenCV, DDS, I/O or logging.
add_library(daisy_geometry
  camera.cpp
  rotation.cpp
  homography.cpp
  homography_decomposition.cpp
  pose_estimation.cpp
  plane_pose.cpp
  greenhouse_cases.cpp
  uav_regulation.cpp
)
target_include_directories(daisy_geometry PUBLIC ${PROJECT_SOURCE_DIR}/common)
target_link_libraries(daisy_geometry PUBLIC Eigen3::Eigen)
target_compile_options(daisy_geometry PRIVATE ${DAISY_WARNINGS})
# The estimators' small fixed-size loops gain about 7% at -O3 over RelWithDebInfo's -O2
# (bench_geometry's BM_PlanarPose_Daisy).
target_compile_options(daisy_geometry PRIVATE $<$<NOT:$<CONFIG:Debug>>:-O3>)
daisy_forbid_dds(daisy_geometry)
