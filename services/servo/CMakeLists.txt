# daisy-servo: each drone's regulation errors to a velocity command (2½-D visual servoing).
add_library(daisy_servo_core STATIC servo_core.cpp)
target_include_directories(daisy_servo_core PUBLIC ${PROJECT_SOURCE_DIR}/services)
target_link_libraries(daisy_servo_core PUBLIC daisy_messages Eigen3::Eigen)
daisy_forbid_dds(daisy_servo_core)
target_compile_options(daisy_servo_core PRIVATE ${DAISY_WARNINGS})

add_executable(daisy-servo main.cpp servo_node.cpp)
target_link_libraries(daisy-servo PRIVATE daisy_servo_core daisy_runtime)
target_compile_options(daisy-servo PRIVATE ${DAISY_WARNINGS})
