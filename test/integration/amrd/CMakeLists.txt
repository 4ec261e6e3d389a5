# amrd as deployed, over real Fast DDS between real processes (domains 140-159): the traffic
# server, amrd on emulated wheel modules (--can virtual) and `amr ctl`. Not THREADED: the
# children use the uninstrumented libfastrtps (see comm_traffic); RobotThreads itself is
# covered under TSan by test_robot_threads.
if(TARGET amr AND TARGET amrd)
  amr_add_test(test_integration_amrd SOURCES test_amrd.cpp test_amrd_ros2.cpp
               ${AMR_FASTDDS_SANITIZER_OPTIONS}
               LIBS amr_comm amr_traffic amr_test_support LABELS integration TIMEOUT 400
               NO_GTEST_MAIN)
  if(TARGET test_integration_amrd)
    add_dependencies(test_integration_amrd amrd amr amr-traffic-server)
    target_include_directories(test_integration_amrd PRIVATE
                               ${CMAKE_SOURCE_DIR}/test/integration/comm_traffic)
    target_compile_definitions(test_integration_amrd PRIVATE
      AMR_AMRD="$<TARGET_FILE:amrd>" AMR_TOOL="$<TARGET_FILE:amr>"
      AMR_TRAFFIC_SERVER="$<TARGET_FILE:amr-traffic-server>")
  endif()
endif()
