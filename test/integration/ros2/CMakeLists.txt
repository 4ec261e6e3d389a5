# The ROS 2 face seen by an independent witness (domains 13-19): the ROS 2 messages compiled
# from our own rosidl-form IDL (idl/<pkg>/msg/<Type>.idl, written from the public .msg files,
# not from comm/idl/ros2_msgs.idl), so a layout slip in the product's IDL shows up as a
# failed deserialization or a wrong field here. The test links no product library but the test
# support (amr_core only): a Fast DDS participant made from config/ros2/fastdds_local.xml, as a
# ROS 2 user's would be.
find_package(fastcdr REQUIRED)
find_package(fastrtps REQUIRED)
find_program(FASTDDSGEN fastddsgen REQUIRED)

set(idl_dir ${CMAKE_CURRENT_SOURCE_DIR}/idl)
set(gen_dir ${CMAKE_CURRENT_BINARY_DIR}/generated)
set(packages builtin_interfaces std_msgs geometry_msgs nav_msgs sensor_msgs tf2_msgs
             visualization_msgs nav2_msgs)
set(gen_sources)
set(gen_commands)
set(all_idl)
foreach(pkg IN LISTS packages)
  file(GLOB pkg_idl CONFIGURE_DEPENDS ${idl_dir}/${pkg}/msg/*.idl)
  list(SORT pkg_idl)
  list(APPEND all_idl ${pkg_idl})
  foreach(idl IN LISTS pkg_idl)
    get_filename_component(type ${idl} NAME_WE)
    list(APPEND gen_sources ${gen_dir}/${pkg}/msg/${type}.cxx
         ${gen_dir}/${pkg}/msg/${type}PubSubTypes.cxx)
  endforeach()
  # fastddsgen also writes every included type next to the including one; only each
  # package's own files are compiled, the copies are never seen (same include guards).
  list(APPEND gen_commands COMMAND ${CMAKE_COMMAND} -E make_directory ${gen_dir}/${pkg}/msg
       COMMAND ${FASTDDSGEN} -cs -replace -I ${idl_dir} -d ${gen_dir}/${pkg}/msg ${pkg_idl})
endforeach()
# One command for all packages: the per-package runs write the same included files, which two
# parallel commands would race on.
add_custom_command(OUTPUT ${gen_sources} ${gen_commands} DEPENDS ${all_idl}
                   COMMENT "fastddsgen: the ROS 2 witness's message types" VERBATIM)
add_library(amr_ros2_witness_msgs STATIC ${gen_sources})
target_include_directories(amr_ros2_witness_msgs SYSTEM PUBLIC ${gen_dir})
target_link_libraries(amr_ros2_witness_msgs PUBLIC fastrtps fastcdr)

if(TARGET amrd AND TARGET amr-traffic-server AND TARGET amr)
  amr_add_test(test_integration_ros2_face SOURCES test_ros2_face.cpp ros2_witness.cpp ros2_site.cpp
               ${AMR_FASTDDS_SANITIZER_OPTIONS}
               LIBS amr_ros2_witness_msgs amr_test_support LABELS integration TIMEOUT 180
               NO_GTEST_MAIN)
  if(TARGET test_integration_ros2_face)
    add_dependencies(test_integration_ros2_face amrd amr amr-traffic-server)
    # The header-only ChildProcess of the multi-process tests (no product library).
    target_include_directories(test_integration_ros2_face PRIVATE
                               ${CMAKE_SOURCE_DIR}/test/integration/comm_traffic)
    target_compile_definitions(test_integration_ros2_face PRIVATE
      AMR_AMRD="$<TARGET_FILE:amrd>" AMR_TOOL="$<TARGET_FILE:amr>"
      AMR_TRAFFIC_SERVER="$<TARGET_FILE:amr-traffic-server>")
  endif()
endif()
