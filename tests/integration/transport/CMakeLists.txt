# Multi-process transport tests: real DDS traffic on loopback (label integration) and between
# network namespaces the test creates (label netns). Domain ids: interop 10-17, large samples
# 30-41, netns 60-69, discovery 70-79, shared Cyclone domain 80-81, local image readers 82-83;
# the benchmark uses 50-59.
# (validation uses 100-119, 124-125.) Interop needs both vendors.
if(NOT DAISY_WITH_FASTDDS OR NOT DAISY_WITH_CYCLONEDDS)
  return()
endif()
add_executable(transport_peer transport_peer.cpp)
target_link_libraries(transport_peer PRIVATE daisy_transport daisy_transport_test_samples)
target_compile_options(transport_peer PRIVATE ${DAISY_WARNINGS})
set_target_properties(transport_peer PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)

daisy_test(transport_interop_test SOURCES interop_test.cpp LIBS daisy_transport LABELS integration TIMEOUT 400)
target_compile_definitions(transport_interop_test PRIVATE DAISY_TRANSPORT_PEER="$<TARGET_FILE:transport_peer>")
add_dependencies(transport_interop_test transport_peer)

# Raw vendor writers (the vendor API and generated types, no daisy writer) for receive validation.
add_executable(transport_raw_writer raw_writer_main.cpp)
target_compile_options(transport_raw_writer PRIVATE ${DAISY_WARNINGS})
set_target_properties(transport_raw_writer PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
foreach(vendor fastdds cyclonedds)
  add_library(transport_raw_${vendor} STATIC raw_${vendor}_writer.cpp)
  target_include_directories(transport_raw_${vendor} PRIVATE ${CMAKE_BINARY_DIR}/common/transport/generated/${vendor})
  target_link_libraries(transport_raw_${vendor} PUBLIC daisy_transport daisy_transport_test_samples)
  target_compile_options(transport_raw_${vendor} PRIVATE ${DAISY_WARNINGS})
  target_link_libraries(transport_raw_writer PRIVATE transport_raw_${vendor})
endforeach()

daisy_test(transport_receive_validation_test SOURCES receive_validation_test.cpp
  LIBS daisy_transport daisy_transport_test_samples LABELS integration TIMEOUT 300)
target_compile_definitions(transport_receive_validation_test PRIVATE
  DAISY_TRANSPORT_RAW_WRITER="$<TARGET_FILE:transport_raw_writer>")
add_dependencies(transport_receive_validation_test transport_raw_writer)

# A reader of the idlc type through Cyclone's C API, for what daisy's Cyclone Image type writes.
add_executable(transport_raw_image_reader raw_cyclonedds_image_reader.cpp)
target_include_directories(transport_raw_image_reader PRIVATE ${CMAKE_BINARY_DIR}/common/transport/generated/cyclonedds)
target_link_libraries(transport_raw_image_reader PRIVATE daisy_transport daisy_transport_test_samples)
target_compile_options(transport_raw_image_reader PRIVATE ${DAISY_WARNINGS})
set_target_properties(transport_raw_image_reader PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)

daisy_test(transport_large_image_test SOURCES large_image_test.cpp LIBS daisy_transport LABELS integration TIMEOUT 400)
target_compile_definitions(transport_large_image_test PRIVATE DAISY_TRANSPORT_PEER="$<TARGET_FILE:transport_peer>"
  DAISY_RAW_IMAGE_READER="$<TARGET_FILE:transport_raw_image_reader>")
add_dependencies(transport_large_image_test transport_peer transport_raw_image_reader)

# Network namespaces (root only): label netns; each case makes and deletes its own namespaces.
daisy_test(transport_netns_test SOURCES netns_test.cpp LIBS daisy_transport LABELS "integration;netns" TIMEOUT 300)
target_compile_definitions(transport_netns_test PRIVATE DAISY_TRANSPORT_PEER="$<TARGET_FILE:transport_peer>")
add_dependencies(transport_netns_test transport_peer)
set_tests_properties(transport_netns_test PROPERTIES RUN_SERIAL TRUE)

daisy_test(transport_discovery_server_test SOURCES discovery_server_test.cpp LIBS daisy_transport
  LABELS integration TIMEOUT 200)
target_compile_definitions(transport_discovery_server_test PRIVATE DAISY_TRANSPORT_PEER="$<TARGET_FILE:transport_peer>")
add_dependencies(transport_discovery_server_test transport_peer)
# Best-effort 83 MB/s streams lose frames when other tests compete for the 2 cores: run alone.
set_tests_properties(transport_large_image_test PROPERTIES RUN_SERIAL TRUE)

daisy_test(transport_cyclonedds_shared_domain_test SOURCES cyclonedds_shared_domain_test.cpp LIBS daisy_transport
  LABELS integration TIMEOUT 60)
daisy_test(transport_local_image_readers_test SOURCES local_image_readers_test.cpp
  LIBS daisy_transport daisy_transport_test_samples LABELS integration TIMEOUT 60)
