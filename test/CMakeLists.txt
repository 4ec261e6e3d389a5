# Tests mirror the source tree: unit/<module>/, plus integration/, hil/, fuzz/ and bench/.
# Each folder joins as soon as it has a CMakeLists.txt.
add_subdirectory(support)
foreach(module IN LISTS AMR_MODULES)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/unit/${module}/CMakeLists.txt)
    add_subdirectory(unit/${module})
  endif()
endforeach()
foreach(folder integration hil fuzz bench lint)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/CMakeLists.txt)
    add_subdirectory(${folder})
  endif()
endforeach()
