# The deployment for real: the image, the compose files under podman-compose, `daisy watch` against them,
# and an outside DDS program on the compose network (tests/deploy/README.md). Label deploy; root only
# (podman, networks). DDS domain 41 inside the test's own compose network.

# The outside participant: its own idlc run on idl/daisy.idl, Cyclone's C API, nothing of daisy's code.
find_package(CycloneDDS REQUIRED)
find_program(IDLC idlc REQUIRED)
set(outside_idl_out ${CMAKE_CURRENT_BINARY_DIR}/idlc)
add_custom_command(
  OUTPUT ${outside_idl_out}/daisy.c ${outside_idl_out}/daisy.h
  COMMAND ${CMAKE_COMMAND} -E make_directory ${outside_idl_out}
  COMMAND ${IDLC} -o ${outside_idl_out} ${PROJECT_SOURCE_DIR}/idl/daisy.idl
  DEPENDS ${PROJECT_SOURCE_DIR}/idl/daisy.idl
  COMMENT "idlc idl/daisy.idl (outside participant)"
  VERBATIM)
add_executable(deploy_outside_pose_reader outside_pose_reader.c ${outside_idl_out}/daisy.c)
target_include_directories(deploy_outside_pose_reader PRIVATE ${outside_idl_out})
target_link_libraries(deploy_outside_pose_reader PRIVATE CycloneDDS::ddsc)
set_target_properties(deploy_outside_pose_reader PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)

add_test(NAME deploy_compose
         COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/deploy_test.py --source ${PROJECT_SOURCE_DIR}
                 --bin-dir ${CMAKE_BINARY_DIR}/bin --outside-reader $<TARGET_FILE:deploy_outside_pose_reader>)
set_tests_properties(deploy_compose PROPERTIES LABELS "deploy" TIMEOUT 1500 RUN_SERIAL TRUE SKIP_RETURN_CODE 77)

# The image built from source by its own multi-stage Dockerfile (target runtime), then the greenhouse
# phase: too long for CI beside the rest (label image_from_source, left out of `make test`; run it with
# `make test-image`).
add_test(NAME deploy_image_from_source
         COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/deploy_test.py --source ${PROJECT_SOURCE_DIR}
                 --bin-dir ${CMAKE_BINARY_DIR}/bin --outside-reader $<TARGET_FILE:deploy_outside_pose_reader>
                 --from-source --phases greenhouse)
set_tests_properties(deploy_image_from_source PROPERTIES LABELS "image_from_source" TIMEOUT 7200 RUN_SERIAL TRUE
  SKIP_RETURN_CODE 77)
