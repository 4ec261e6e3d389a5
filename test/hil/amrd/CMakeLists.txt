# HIL on SocketCAN vcan0: amrd (its real driver and control loop on SocketCAN), two emulated
# wheel modules (`amr wheel-emu`) and the traffic server as separate processes, Fast DDS on the
# VM's loopback; candump records the trace. Through scripts/hil-vm like test/hil/control.
if(AMR_SANITIZER STREQUAL "tsan")
  return()  # the tsan build runs threaded unit tests only
endif()
if(NOT TARGET amrd OR NOT TARGET amr)
  return()
endif()
add_executable(test_hil_amrd test_hil_amrd.cpp)
set_target_properties(test_hil_amrd PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
target_link_libraries(test_hil_amrd PRIVATE amr_hal amr_traffic amr_test_support amr_warnings
                                            GTest::gtest GTest::gtest_main)
add_dependencies(test_hil_amrd amr amrd amr-traffic-server)
add_test(NAME hil_amrd
         COMMAND ${CMAKE_SOURCE_DIR}/scripts/hil-vm --build-dir ${CMAKE_BINARY_DIR}
                 --bins "amr amrd amr-traffic-server" $<TARGET_FILE:test_hil_amrd>)
set_tests_properties(hil_amrd PROPERTIES LABELS "hil" TIMEOUT 600 RUN_SERIAL TRUE
                     ENVIRONMENT "AMR_SOURCE_DIR=${CMAKE_SOURCE_DIR}")
