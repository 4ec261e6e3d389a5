# amr_add_module(<folder> [DEPS <amr targets>...] [PUBLIC_LIBS ...] [PRIVATE_LIBS ...])
#
# One library per source folder: target amr_<folder>, sources src/*.cpp, public headers
# include/amr/<folder>/. Dependencies are explicit; there are no global include directories.
function(amr_add_module folder)
  cmake_parse_arguments(ARG "" "" "DEPS;PUBLIC_LIBS;PRIVATE_LIBS;EXTRA_SOURCES" ${ARGN})
  set(target amr_${folder})
  file(GLOB_RECURSE sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
  list(APPEND sources ${ARG_EXTRA_SOURCES})
  if(sources)
    add_library(${target} STATIC ${sources})
    target_include_directories(${target} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                         PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
    target_link_libraries(${target} PUBLIC ${ARG_DEPS} ${ARG_PUBLIC_LIBS}
                                    PRIVATE amr_warnings ${ARG_PRIVATE_LIBS})
  else()
    add_library(${target} INTERFACE)
    target_include_directories(${target} INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
    target_link_libraries(${target} INTERFACE ${ARG_DEPS} ${ARG_PUBLIC_LIBS})
  endif()
  add_library(amr::${folder} ALIAS ${target})
endfunction()
