cmake_minimum_required(VERSION 3.25)
project(daisy VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

option(DAISY_WITH_FASTDDS "Build the Fast DDS transport backend" ON)
option(DAISY_WITH_CYCLONEDDS "Build the Cyclone DDS transport backend" ON)
option(DAISY_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(DAISY_BUILD_BENCHMARKS "Build the benchmarks in tests/bench" ON)

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

# Warnings are errors for our own code only; generated code is compiled without them.
set(DAISY_WARNINGS -Wall -Wextra -Wpedantic)
if(DAISY_SANITIZE)
  # -O1 keeps every check but runs the Eigen-heavy unit tests many times faster than -O0.
  add_compile_options(-O1 -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(GTest REQUIRED)
find_package(Threads REQUIRED)

enable_testing()
include(GoogleTest)

# daisy_test(NAME SOURCES... LIBS ... LABELS ...): one GoogleTest executable registered with ctest.
function(daisy_test name)
  cmake_parse_arguments(ARG "" "TIMEOUT" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_compile_options(${name} PRIVATE ${DAISY_WARNINGS})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 300)
  endif()
  add_test(NAME ${name} COMMAND ${name} --gtest_color=no)
  set_tests_properties(${name} PROPERTIES TIMEOUT ${ARG_TIMEOUT} LABELS "${ARG_LABELS}")
  if("unit" IN_LIST ARG_LABELS)
    set_property(GLOBAL APPEND PROPERTY DAISY_UNIT_TEST_TARGETS ${name})
  endif()
endfunction()

list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)
include(DaisyDdsFree)

add_subdirectory(common)
add_subdirectory(services)
add_subdirectory(tools)
add_subdirectory(tests)

daisy_check_all_dds_free()

# `unit-tests` builds only what the tests labelled `unit` run, so the sanitizer build skips the rest.
get_property(daisy_unit_test_targets GLOBAL PROPERTY DAISY_UNIT_TEST_TARGETS)
add_custom_target(unit-tests)
add_dependencies(unit-tests ${daisy_unit_test_targets} daisy-scenario-check)
