# The ROS 2 wheels export targets whose INTERFACE_INCLUDE_DIRECTORIES name include
# directories of the machine they were built on (e.g. /opt/python/cp311-cp311/include/...).
# CMake's generate step rejects a non-existent include directory. Called at the end of
# configuration, when every imported target exists: a missing Python include directory is
# replaced by this interpreter's, any other missing entry is dropped.
function(_lab_fix_imported_includes)
  get_property(_targets DIRECTORY PROPERTY IMPORTED_TARGETS)
  foreach(_t IN LISTS _targets)
    get_target_property(_dirs ${_t} INTERFACE_INCLUDE_DIRECTORIES)
    if(NOT _dirs)
      continue()
    endif()
    set(_kept "")
    foreach(_d IN LISTS _dirs)
      if(_d MATCHES "^\\$<" OR EXISTS "${_d}")
        list(APPEND _kept "${_d}")
      elseif(_d MATCHES "/include/python3" AND Python3_INCLUDE_DIRS)
        list(APPEND _kept ${Python3_INCLUDE_DIRS})
      endif()
    endforeach()
    set_target_properties(${_t} PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_kept}")
  endforeach()
endfunction()
