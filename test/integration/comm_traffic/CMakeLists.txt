# Multi-process tests over real Fast DDS: amr-traffic-server and robot-side processes.
add_executable(comm_traffic_robot_process robot_process.cpp
               ${AMR_FASTDDS_SANITIZER_OPTIONS})
target_link_libraries(comm_traffic_robot_process PRIVATE amr_comm amr_traffic amr_warnings)
set_target_properties(comm_traffic_robot_process PROPERTIES RUNTIME_OUTPUT_DIRECTORY
                                                            ${CMAKE_BINARY_DIR}/tests)
amr_add_test(test_integration_comm_traffic SOURCES test_comm_traffic.cpp
             ${AMR_FASTDDS_SANITIZER_OPTIONS}
             LIBS amr_traffic_server_node amr_test_support
             LABELS integration TIMEOUT 150 NO_GTEST_MAIN)
# Not THREADED: under TSan the child processes halt on mutex reports from inside the
# uninstrumented libfastrtps (StatelessWriter::send_nts); the in-process contract suite
# (test_comm_port_contract) covers our threaded code under TSan.
if(TARGET test_integration_comm_traffic)
  add_dependencies(test_integration_comm_traffic comm_traffic_robot_process amr-traffic-server)
  target_compile_definitions(test_integration_comm_traffic PRIVATE
    AMR_ROBOT_PROCESS="$<TARGET_FILE:comm_traffic_robot_process>"
    AMR_TRAFFIC_SERVER="$<TARGET_FILE:amr-traffic-server>")
endif()
amr_add_test(test_integration_server_node SOURCES test_server_node.cpp
             LIBS amr_traffic_server_node amr_test_support LABELS integration)
