add_executable(daisy-scenario-check main.cpp)
target_link_libraries(daisy-scenario-check PRIVATE daisy_scenario)
target_compile_options(daisy-scenario-check PRIVATE ${DAISY_WARNINGS})
