# The localization math every service, tool and test shares: the site model, camera intake, the
# greenhouse paper's cases through common/geometry, daisy's rig estimator, daisy chaining and the
# mothership's site. Eigen, geometry, scenario and mapping only: no DDS, no OpenCV.
add_library(daisy_localization
  camera_intake.cpp
  gated_mean.cpp
  loop_closure.cpp
  odometry.cpp
  pose_jacobians.cpp
  pose_mixture.cpp
  pose_track.cpp
  reference_view.cpp
  rig_estimator.cpp
  seed_estimator.cpp
  site.cpp
  target_chaining.cpp
  target_homography.cpp
  target_view.cpp
  uav_homography.cpp
  uav_site.cpp
)
target_include_directories(daisy_localization PUBLIC ${PROJECT_SOURCE_DIR}/common)
target_link_libraries(daisy_localization PUBLIC daisy_geometry daisy_scenario daisy_mapping daisy_runtime_base)
target_compile_options(daisy_localization PRIVATE ${DAISY_WARNINGS})
daisy_forbid_dds(daisy_localization)
