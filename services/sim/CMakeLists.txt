# daisy-sim: plays a scenario and publishes its truth.
add_library(daisy_sim_core STATIC sim_core.cpp wheel_odometry.cpp)
target_include_directories(daisy_sim_core PUBLIC ${PROJECT_SOURCE_DIR}/services)
target_link_libraries(daisy_sim_core PUBLIC daisy_scenario daisy_runtime_base)
daisy_forbid_dds(daisy_sim_core)
target_compile_options(daisy_sim_core PRIVATE ${DAISY_WARNINGS})

add_executable(daisy-sim main.cpp sim_node.cpp)
target_link_libraries(daisy-sim PRIVATE daisy_sim_core daisy_runtime)
target_compile_options(daisy-sim PRIVATE ${DAISY_WARNINGS})
