# The ROS 2 face seen by a second DDS implementation, as a ROS 2 node on rmw_cyclonedds meets
# it: Eclipse Cyclone DDS (Debian's cyclonedds-dev, scripts/setup), the messages compiled by
# Cyclone's idlc from the independent witness IDL of ../ros2/idl (written from the public .msg
# files). Links no product library: only the test support (amr_core) and Cyclone.
find_package(CycloneDDS REQUIRED)

set(idl_dir ${CMAKE_CURRENT_SOURCE_DIR}/../ros2/idl)
file(GLOB_RECURSE witness_idl CONFIGURE_DEPENDS ${idl_dir}/*.idl)
list(SORT witness_idl)
# final: the extensibility rosidl's IDL has (and what idlc assumes today, said explicitly).
idlc_generate(TARGET amr_ros2_cyclone_idl FILES ${witness_idl} BASE_DIR ${idl_dir}
              INCLUDES ${idl_dir} DEFAULT_EXTENSIBILITY final FEATURES case-sensitive)
# Generated C is third-party style: compiled without our warnings, included as SYSTEM.
add_library(amr_ros2_cyclone_msgs STATIC)
target_link_libraries(amr_ros2_cyclone_msgs PRIVATE amr_ros2_cyclone_idl PUBLIC CycloneDDS::ddsc)
target_include_directories(amr_ros2_cyclone_msgs SYSTEM PUBLIC ${CMAKE_CURRENT_BINARY_DIR})

if(TARGET amrd AND TARGET amr-traffic-server AND TARGET amr)
  amr_add_test(test_integration_ros2_cyclone
               SOURCES test_ros2_cyclone.cpp cyclone_witness.cpp ../ros2/ros2_site.cpp
               LIBS amr_ros2_cyclone_msgs amr_test_support LABELS integration TIMEOUT 120
               NO_GTEST_MAIN)
  if(TARGET test_integration_ros2_cyclone)
    add_dependencies(test_integration_ros2_cyclone amrd amr amr-traffic-server)
    target_include_directories(test_integration_ros2_cyclone PRIVATE
                               ${CMAKE_SOURCE_DIR}/test/integration/comm_traffic
                               ${CMAKE_SOURCE_DIR}/test/integration/ros2)
    target_compile_definitions(test_integration_ros2_cyclone PRIVATE
      AMR_AMRD="$<TARGET_FILE:amrd>" AMR_TOOL="$<TARGET_FILE:amr>"
      AMR_TRAFFIC_SERVER="$<TARGET_FILE:amr-traffic-server>")
  endif()
endif()
