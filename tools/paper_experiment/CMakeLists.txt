add_library(daisy_paper_experiment greenhouse_experiment.cpp)
target_include_directories(daisy_paper_experiment PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(daisy_paper_experiment PUBLIC daisy_localization)
target_compile_options(daisy_paper_experiment PRIVATE ${DAISY_WARNINGS})

add_executable(daisy-paper-experiment main.cpp)
target_link_libraries(daisy-paper-experiment PRIVATE daisy_paper_experiment)
target_compile_options(daisy-paper-experiment PRIVATE ${DAISY_WARNINGS})
daisy_forbid_dds(daisy_paper_experiment)
