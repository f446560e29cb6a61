# Multi-process transport tests: real DDS traffic on loopback (label integration) and between
# network namespaces the test creates (label netns). Domain ids: interop 10-19, validation 20-29,
# large samples 30-39, netns 60-69, discovery 70-79; the benchmark uses 50-59.
add_executable(transport_peer transport_peer.cpp)
target_link_libraries(transport_peer PRIVATE daisy_transport daisy_transport_test_samples)
target_compile_options(transport_peer PRIVATE ${DAISY_WARNINGS})
set_target_properties(transport_peer PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)

daisy_test(transport_interop_test SOURCES interop_test.cpp LIBS daisy_transport LABELS integration TIMEOUT 400)
target_compile_definitions(transport_interop_test PRIVATE DAISY_TRANSPORT_PEER="$<TARGET_FILE:transport_peer>")
add_dependencies(transport_interop_test transport_peer)
