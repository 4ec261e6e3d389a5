# DDS edge: wire types (IDL -> C++ by fastddsgen at build time, never committed), participants
# with transport profiles, topics and QoS, typed writers / readers, converters to core types,
# and the robot / server ports in a Fast DDS and an in-process implementation.
find_package(fastcdr REQUIRED)
find_package(fastrtps REQUIRED)
find_program(FASTDDSGEN fastddsgen REQUIRED)

# amr_msgs.idl: the product's own types; ros2_msgs.idl: the ROS 2 messages of the ROS 2 face
# (nav_msgs/Path on /<robot>/plan, the comm.ros2 topics), compiled case-sensitive (-cs) as
# DESIGN.md asks for the ROS 2 IDL.
set(gen_dir ${CMAKE_CURRENT_BINARY_DIR}/generated/amr/msg)
set(gen_sources)
set(gen_headers)
foreach(idl_name amr_msgs ros2_msgs)
  set(idl ${CMAKE_CURRENT_SOURCE_DIR}/idl/${idl_name}.idl)
  set(sources ${gen_dir}/${idl_name}.cxx ${gen_dir}/${idl_name}PubSubTypes.cxx)
  set(headers ${gen_dir}/${idl_name}.h ${gen_dir}/${idl_name}PubSubTypes.h)
  set(case_flag)
  if(idl_name STREQUAL "ros2_msgs")
    set(case_flag -cs)
  endif()
  add_custom_command(
    OUTPUT ${sources} ${headers}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${gen_dir}
    COMMAND ${FASTDDSGEN} ${case_flag} -replace -d ${gen_dir} ${idl}
    DEPENDS ${idl}
    COMMENT "fastddsgen: generating the wire types from ${idl_name}.idl"
    VERBATIM)
  list(APPEND gen_sources ${sources})
  list(APPEND gen_headers ${headers})
endforeach()

# Generated code is third-party style: compiled without our -Werror, included as SYSTEM.
add_library(amr_comm_msgs STATIC ${gen_sources} ${gen_headers})
target_include_directories(amr_comm_msgs SYSTEM PUBLIC ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(amr_comm_msgs PUBLIC fastrtps fastcdr)

amr_add_module(comm DEPS amr_core amr_config amr_traffic PUBLIC_LIBS amr_comm_msgs fastrtps
               Threads::Threads)

# Sanitizer defaults for executables that use Fast DDS (see the file): add it to their sources.
set(AMR_FASTDDS_SANITIZER_OPTIONS ${CMAKE_CURRENT_SOURCE_DIR}/sanitizer/fastdds_sanitizer_options.cpp
    CACHE INTERNAL "")
