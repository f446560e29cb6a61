# daisy_transport: the only code that knows DDS. Generated types (fastddsgen, idlc) live in the
# build tree, in one library shared by every target: daisy_transport_types.
set(DAISY_IDL ${PROJECT_SOURCE_DIR}/idl/daisy.idl)
set(DAISY_IDL_OUT ${CMAKE_CURRENT_BINARY_DIR}/generated)

# The plain message structs (messages.hpp includes no DDS header): what cores that produce wire data use.
add_library(daisy_messages INTERFACE)
target_include_directories(daisy_messages INTERFACE ${PROJECT_SOURCE_DIR}/common)

add_library(daisy_transport_types STATIC)
set_target_properties(daisy_transport_types PROPERTIES POSITION_INDEPENDENT_CODE ON)

if(DAISY_WITH_FASTDDS)
  find_package(fastcdr REQUIRED)
  find_package(fastrtps REQUIRED)
  find_program(FASTDDSGEN fastddsgen REQUIRED)
  set(fast_out ${DAISY_IDL_OUT}/fastdds)
  add_custom_command(
    OUTPUT ${fast_out}/daisy.cxx ${fast_out}/daisy.h ${fast_out}/daisyPubSubTypes.cxx ${fast_out}/daisyPubSubTypes.h
    COMMAND ${CMAKE_COMMAND} -E make_directory ${fast_out}
    COMMAND ${FASTDDSGEN} -replace -d ${fast_out} ${DAISY_IDL} > ${fast_out}/fastddsgen.log
    DEPENDS ${DAISY_IDL}
    COMMENT "fastddsgen idl/daisy.idl"
    VERBATIM)
  target_sources(daisy_transport_types PRIVATE ${fast_out}/daisy.cxx ${fast_out}/daisyPubSubTypes.cxx)
  target_link_libraries(daisy_transport_types PUBLIC fastrtps fastcdr)
endif()

if(DAISY_WITH_CYCLONEDDS)
  find_package(CycloneDDS REQUIRED)
  find_program(IDLC idlc REQUIRED)
  set(cyc_out ${DAISY_IDL_OUT}/cyclonedds)
  add_custom_command(
    OUTPUT ${cyc_out}/daisy.c ${cyc_out}/daisy.h
    COMMAND ${CMAKE_COMMAND} -E make_directory ${cyc_out}
    COMMAND ${IDLC} -o ${cyc_out} ${DAISY_IDL}
    DEPENDS ${DAISY_IDL}
    COMMENT "idlc idl/daisy.idl"
    VERBATIM)
  target_sources(daisy_transport_types PRIVATE ${cyc_out}/daisy.c)
  target_link_libraries(daisy_transport_types PUBLIC CycloneDDS::ddsc)
endif()
if(NOT DAISY_WITH_FASTDDS AND NOT DAISY_WITH_CYCLONEDDS)
  message(FATAL_ERROR "daisy_transport needs DAISY_WITH_FASTDDS or DAISY_WITH_CYCLONEDDS")
endif()
# Both generators write daisy.h: include them as "daisy.h" only from the matching backend folder.
target_include_directories(daisy_transport_types INTERFACE ${DAISY_IDL_OUT})

add_library(daisy_transport
  heap_tuning.cpp
  image_cdr.cpp
  pixel_buffer_pool.cpp
  shared_memory_budget.cpp
  options.cpp
  participant.cpp
  qos.cpp
  validation.cpp
)
target_include_directories(daisy_transport PUBLIC ${PROJECT_SOURCE_DIR}/common)
target_link_libraries(daisy_transport PUBLIC Threads::Threads PRIVATE Eigen3::Eigen daisy_transport_types)
target_compile_options(daisy_transport PRIVATE ${DAISY_WARNINGS})

if(DAISY_WITH_FASTDDS)
  # Conversion and backend sources see only the fastddsgen headers.
  add_library(daisy_transport_fastdds OBJECT fastdds/fastdds_convert.cpp fastdds/fastdds_qos.cpp fastdds/fastdds_backend.cpp)
  target_include_directories(daisy_transport_fastdds PUBLIC ${PROJECT_SOURCE_DIR}/common ${DAISY_IDL_OUT}/fastdds)
  target_link_libraries(daisy_transport_fastdds PUBLIC fastrtps fastcdr)
  target_compile_options(daisy_transport_fastdds PRIVATE ${DAISY_WARNINGS})
  add_dependencies(daisy_transport_fastdds daisy_transport_types)
  set_target_properties(daisy_transport_fastdds PROPERTIES POSITION_INDEPENDENT_CODE ON)
  target_sources(daisy_transport PRIVATE $<TARGET_OBJECTS:daisy_transport_fastdds>)
  target_compile_definitions(daisy_transport PUBLIC DAISY_HAVE_FASTDDS=1)
endif()
if(DAISY_WITH_CYCLONEDDS)
  add_library(daisy_transport_cyclonedds OBJECT cyclonedds/cyclonedds_convert.cpp cyclonedds/cyclonedds_image_type.cpp
    cyclonedds/cyclonedds_qos.cpp cyclonedds/cyclonedds_backend.cpp)
  target_include_directories(daisy_transport_cyclonedds PUBLIC ${PROJECT_SOURCE_DIR}/common ${DAISY_IDL_OUT}/cyclonedds)
  target_link_libraries(daisy_transport_cyclonedds PUBLIC CycloneDDS::ddsc)
  target_compile_options(daisy_transport_cyclonedds PRIVATE ${DAISY_WARNINGS})
  add_dependencies(daisy_transport_cyclonedds daisy_transport_types)
  set_target_properties(daisy_transport_cyclonedds PROPERTIES POSITION_INDEPENDENT_CODE ON)
  target_sources(daisy_transport PRIVATE $<TARGET_OBJECTS:daisy_transport_cyclonedds>)
  target_compile_definitions(daisy_transport PUBLIC DAISY_HAVE_CYCLONEDDS=1)
endif()
target_link_libraries(daisy_transport PUBLIC daisy_transport_types)
