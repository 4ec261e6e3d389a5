# Faults on the wire between real processes over real Fast DDS (domains 220-231): malformed
# samples on every topic the traffic server and amrd read; kill -9 and restart of a real
# amr-traffic-server between real robot clients, with and without a journal; what a server
# without a journal publishes at start, and a robot losing its pose writer. Not THREADED:
# the children use the uninstrumented libfastrtps (see comm_traffic); ASan + UBSan run them.
if(NOT TARGET amrd OR NOT TARGET amr-traffic-server)
  return()
endif()
amr_add_test(test_integration_malformed_flood SOURCES test_malformed_flood.cpp
             test_malformed_flood_ros2.cpp
             ${AMR_FASTDDS_SANITIZER_OPTIONS}
             LIBS amr_comm amr_traffic amr_test_support LABELS integration faults TIMEOUT 400
             NO_GTEST_MAIN)
amr_add_test(test_integration_server_restart SOURCES test_server_restart.cpp
             ${AMR_FASTDDS_SANITIZER_OPTIONS}
             LIBS amr_comm amr_traffic amr_test_support LABELS integration faults TIMEOUT 600
             NO_GTEST_MAIN)
amr_add_test(test_integration_server_start SOURCES test_server_start.cpp
             ${AMR_FASTDDS_SANITIZER_OPTIONS}
             LIBS amr_comm amr_traffic amr_test_support LABELS integration TIMEOUT 120
             NO_GTEST_MAIN)
foreach(test_target test_integration_malformed_flood test_integration_server_restart
                    test_integration_server_start)
  if(TARGET ${test_target})
    add_dependencies(${test_target} amrd amr-traffic-server comm_traffic_robot_process)
    target_include_directories(${test_target} PRIVATE
                               ${CMAKE_SOURCE_DIR}/test/integration/comm_traffic)
    target_compile_definitions(${test_target} PRIVATE
      AMR_AMRD="$<TARGET_FILE:amrd>"
      AMR_TRAFFIC_SERVER="$<TARGET_FILE:amr-traffic-server>"
      AMR_ROBOT_PROCESS="$<TARGET_FILE:comm_traffic_robot_process>")
  endif()
endforeach()
