# DDS edge: wire types (IDL -> C++ by fastddsgen at build time, never committed), participants
# with transport profiles, topics and QoS, typed writers / readers, converters to core types,
# and the robot / server ports in a Fast DDS and an in-process implementation.
find_package(fastcdr REQUIRED)
find_package(fastrtps REQUIRED)
find_program(FASTDDSGEN fastddsgen REQUIRED)

set(amr_idl ${CMAKE_CURRENT_SOURCE_DIR}/idl/amr_msgs.idl)
set(gen_dir ${CMAKE_CURRENT_BINARY_DIR}/generated/amr/msg)
set(gen_sources ${gen_dir}/amr_msgs.cxx ${gen_dir}/amr_msgsPubSubTypes.cxx)
set(gen_headers ${gen_dir}/amr_msgs.h ${gen_dir}/amr_msgsPubSubTypes.h)
add_custom_command(
  OUTPUT ${gen_sources} ${gen_headers}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${gen_dir}
  COMMAND ${FASTDDSGEN} -replace -d ${gen_dir} ${amr_idl}
  DEPENDS ${amr_idl}
  COMMENT "fastddsgen: generating the wire types from amr_msgs.idl"
  VERBATIM)

# Generated code is third-party style: compiled without our -Werror, included as SYSTEM.
add_library(amr_comm_msgs STATIC ${gen_sources} ${gen_headers})
target_include_directories(amr_comm_msgs SYSTEM PUBLIC ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(amr_comm_msgs PUBLIC fastrtps fastcdr)

amr_add_module(comm DEPS amr_core amr_config amr_traffic PUBLIC_LIBS amr_comm_msgs fastrtps
               Threads::Threads)

# Sanitizer defaults for executables that use Fast DDS (see the file): add it to their sources.
set(AMR_FASTDDS_SANITIZER_OPTIONS ${CMAKE_CURRENT_SOURCE_DIR}/sanitizer/fastdds_sanitizer_options.cpp
    CACHE INTERNAL "")
