# Fast, in-process transport tests (no DDS traffic): label unit, also run under ASan+UBSan.
add_library(daisy_transport_test_samples INTERFACE)
target_include_directories(daisy_transport_test_samples INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(daisy_transport_test_samples INTERFACE daisy_transport)

daisy_test(transport_validation_test SOURCES validation_test.cpp
  LIBS daisy_transport daisy_transport_test_samples LABELS unit TIMEOUT 60)
daisy_test(transport_options_test SOURCES options_test.cpp LIBS daisy_transport LABELS unit TIMEOUT 60)
daisy_test(transport_pixel_buffer_pool_test SOURCES pixel_buffer_pool_test.cpp LIBS daisy_transport LABELS unit TIMEOUT 60)
daisy_test(transport_shared_memory_budget_test SOURCES shared_memory_budget_test.cpp LIBS daisy_transport LABELS unit
  TIMEOUT 60)
daisy_test(transport_conversion_test SOURCES conversion_test.cpp
  LIBS daisy_transport daisy_transport_test_samples LABELS unit TIMEOUT 60)
if(DAISY_WITH_FASTDDS)
  target_include_directories(transport_conversion_test PRIVATE ${CMAKE_BINARY_DIR}/common/transport/generated/fastdds)
endif()
if(DAISY_WITH_CYCLONEDDS)
  daisy_test(transport_cyclonedds_conversion_test SOURCES cyclonedds_conversion_test.cpp
    LIBS daisy_transport daisy_transport_test_samples LABELS unit TIMEOUT 60)
  target_include_directories(transport_cyclonedds_conversion_test PRIVATE
    ${CMAKE_BINARY_DIR}/common/transport/generated/cyclonedds)
  daisy_test(transport_cyclonedds_image_type_test SOURCES cyclonedds_image_type_test.cpp
    LIBS daisy_transport daisy_transport_test_samples LABELS unit TIMEOUT 60)
  target_include_directories(transport_cyclonedds_image_type_test PRIVATE
    ${CMAKE_BINARY_DIR}/common/transport/generated/cyclonedds)
endif()
