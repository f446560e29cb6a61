# Tests mirror the source tree; each folder with a CMakeLists.txt is added.
foreach(dir support/vision unit/cmake unit/geometry unit/scenario unit/vision unit/mapping unit/localization unit/transport unit/runtime unit/services unit/tools integration deploy bench)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
