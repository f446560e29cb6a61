# DDS-free targets: a service core, or a library cores use, must not link a DDS library, directly or
# through what it links (DESIGN.md, layout).
#   daisy_forbid_dds(TARGET)     marks TARGET
#   daisy_check_all_dds_free()   once every target is known: configuring fails naming the chain of links
set(DAISY_DDS_LIBRARIES daisy_transport daisy_runtime fastrtps fastcdr CycloneDDS::ddsc)

function(daisy_forbid_dds target)
  set_property(GLOBAL APPEND PROPERTY DAISY_DDS_FREE_TARGETS ${target})
endfunction()

function(daisy_check_dds_free target chain)
  get_target_property(type ${target} TYPE)
  if(type STREQUAL "INTERFACE_LIBRARY")
    get_target_property(links ${target} INTERFACE_LINK_LIBRARIES)
  else()
    get_target_property(links ${target} LINK_LIBRARIES)
  endif()
  if(NOT links)
    return()
  endif()
  foreach(link ${links})
    string(REGEX REPLACE "^\\$<LINK_ONLY:(.*)>$" "\\1" link "${link}")
    if(link IN_LIST DAISY_DDS_LIBRARIES)
      message(FATAL_ERROR "${chain} -> ${link}: a core (or a library a core uses) links a DDS library; only the "
                          "services' nodes may (DESIGN.md, layout)")
    endif()
    if(TARGET ${link} AND link MATCHES "^daisy_")
      daisy_check_dds_free(${link} "${chain} -> ${link}")
    endif()
  endforeach()
endfunction()

function(daisy_check_all_dds_free)
  get_property(targets GLOBAL PROPERTY DAISY_DDS_FREE_TARGETS)
  foreach(target ${targets})
    daisy_check_dds_free(${target} ${target})
  endforeach()
endfunction()
