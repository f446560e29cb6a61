# Dependencies point one way: geometry <- scenario <- vision, mapping <- localization <- services; transport and
# runtime serve the services' nodes only (daisy_forbid_dds keeps them out of the cores).
foreach(component geometry scenario vision mapping localization transport runtime)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${component}/CMakeLists.txt)
    add_subdirectory(${component})
  endif()
endforeach()
