# What every service shares: command line, logging, signals, heartbeat and health counters, ids.
find_package(CLI11 REQUIRED)
find_package(spdlog REQUIRED)

# What the cores share without DDS: atomic file writes (the map needs them), stable ids, the network options, the decision
# convention (decision.hpp, header only), msg::Pose <-> geometry::Pose.
add_library(daisy_runtime_base atomic_file.cpp ids.cpp network_options.cpp pose_message.cpp)
target_include_directories(daisy_runtime_base PUBLIC ${PROJECT_SOURCE_DIR}/common)
target_link_libraries(daisy_runtime_base PUBLIC daisy_messages daisy_geometry CLI11::CLI11)
target_compile_options(daisy_runtime_base PRIVATE ${DAISY_WARNINGS})
daisy_forbid_dds(daisy_runtime_base)

# Wire messages <-> the localization code's types: what nodes (and, until they are converted, the UAV
# cores) use; no DDS.
add_library(daisy_localization_messages localization_messages.cpp)
target_include_directories(daisy_localization_messages PUBLIC ${PROJECT_SOURCE_DIR}/common)
target_link_libraries(daisy_localization_messages PUBLIC daisy_localization daisy_runtime_base)
target_compile_options(daisy_localization_messages PRIVATE ${DAISY_WARNINGS})
daisy_forbid_dds(daisy_localization_messages)

add_library(daisy_runtime
  health.cpp
  service.cpp
  stop_signal.cpp
)
target_include_directories(daisy_runtime PUBLIC ${PROJECT_SOURCE_DIR}/common)
target_link_libraries(daisy_runtime PUBLIC daisy_runtime_base daisy_localization_messages daisy_transport daisy_scenario CLI11::CLI11 spdlog::spdlog Threads::Threads)
target_compile_options(daisy_runtime PRIVATE ${DAISY_WARNINGS})

# Detections (common/vision) as daisy/features observations: the feature core and the mothership's goal.
add_library(daisy_detection_message detection_message.cpp)
target_include_directories(daisy_detection_message PUBLIC ${PROJECT_SOURCE_DIR}/common)
target_link_libraries(daisy_detection_message PUBLIC daisy_vision daisy_localization_messages)
target_compile_options(daisy_detection_message PRIVATE ${DAISY_WARNINGS})
daisy_forbid_dds(daisy_detection_message)
