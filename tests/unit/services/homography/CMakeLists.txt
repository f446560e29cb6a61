# Homography service: its core against synthetic views (unit), and the process fed over DDS (integration).
daisy_test(homography_core_test SOURCES homography_core_test.cpp LIBS daisy_homography_core LABELS unit TIMEOUT 60)
