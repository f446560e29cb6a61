# What the vision tests and benchmarks compare with: libapriltag itself, the real photographs.
if(NOT TARGET apriltag::apriltag)  # its config fails when loaded twice
  find_package(apriltag REQUIRED)
endif()
add_library(daisy_test_support_vision STATIC libapriltag_reference.cpp)
target_include_directories(daisy_test_support_vision PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(daisy_test_support_vision PRIVATE ${DAISY_WARNINGS})
target_link_libraries(daisy_test_support_vision PUBLIC daisy_vision PRIVATE apriltag::apriltag)
