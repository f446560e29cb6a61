# What every service shares: command line, logging, signals, heartbeat and health counters, ids.
find_package(CLI11 REQUIRED)
find_package(spdlog REQUIRED)

add_library(daisy_runtime
  atomic_file.cpp
  health.cpp
  ids.cpp
  service.cpp
  site_cameras.cpp
  stop_signal.cpp
)
target_include_directories(daisy_runtime PUBLIC ${PROJECT_SOURCE_DIR}/common)
target_link_libraries(daisy_runtime PUBLIC daisy_transport daisy_scenario CLI11::CLI11 spdlog::spdlog Threads::Threads)
target_compile_options(daisy_runtime PRIVATE ${DAISY_WARNINGS})
