# Dependencies point one way: geometry <- vision <- mapping <- services; transport and runtime serve services.
foreach(component geometry scenario vision mapping transport runtime)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${component}/CMakeLists.txt)
    add_subdirectory(${component})
  endif()
endforeach()
