daisy_test(geometry_camera_test SOURCES camera_test.cpp LIBS daisy_geometry LABELS unit)
