# Eigen only: no OpenCV, DDS, I/O or logging.
add_library(daisy_geometry
  camera.cpp
)
target_include_directories(daisy_geometry PUBLIC ${PROJECT_SOURCE_DIR}/common)
target_link_libraries(daisy_geometry PUBLIC Eigen3::Eigen)
target_compile_options(daisy_geometry PRIVATE ${DAISY_WARNINGS})
