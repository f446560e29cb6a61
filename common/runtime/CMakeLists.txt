# What every service shares: command line, logging, signals, heartbeat and health counters, ids.
find_package(CLI11 REQUIRED)
find_package(spdlog REQUIRED)

# Atomic file writes on their own: the map (common/mapping) needs them without DDS.
add_library(daisy_atomic_file atomic_file.cpp)
target_include_directories(daisy_atomic_file PUBLIC ${PROJECT_SOURCE_DIR}/common)
target_compile_options(daisy_atomic_file PRIVATE ${DAISY_WARNINGS})

add_library(daisy_runtime
  health.cpp
  ids.cpp
  pose_message.cpp
  service.cpp
  site_cameras.cpp
  stop_signal.cpp
)
target_include_directories(daisy_runtime PUBLIC ${PROJECT_SOURCE_DIR}/common)
target_link_libraries(daisy_runtime PUBLIC daisy_atomic_file daisy_transport daisy_scenario CLI11::CLI11 spdlog::spdlog Threads::Threads)
target_compile_options(daisy_runtime PRIVATE ${DAISY_WARNINGS})
