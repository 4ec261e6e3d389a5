# HIL on SocketCAN vcan0: the real control loop (`amr drive`: DriveController in its
# PeriodicLoop thread) and two emulated wheel modules (`amr wheel-emu`) as separate processes;
# the test drives the safety supervisor through its transitions and checks the drive's
# transition lines and candump's trace. Through scripts/hil-vm like test/hil/can; never skipped.
if(AMR_SANITIZER STREQUAL "tsan")
  return()  # the tsan build runs threaded unit tests only
endif()
add_executable(test_hil_control test_hil_control.cpp)
set_target_properties(test_hil_control PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
target_link_libraries(test_hil_control PRIVATE amr_hal amr_test_support amr_warnings
                                               GTest::gtest GTest::gtest_main)
add_dependencies(test_hil_control amr)
# --bins amr: the VM needs the tool belt only (plus this test and candump), not every binary.
add_test(NAME hil_control
         COMMAND ${CMAKE_SOURCE_DIR}/scripts/hil-vm --build-dir ${CMAKE_BINARY_DIR} --bins amr
                 $<TARGET_FILE:test_hil_control>)
# RUN_SERIAL: wall-clock bounds (generous, see the test) on a TCG VM; two VMs at once on two
# shared cores would starve each other.
set_tests_properties(hil_control PROPERTIES LABELS "hil" TIMEOUT 480 RUN_SERIAL TRUE
                     ENVIRONMENT "AMR_SOURCE_DIR=${CMAKE_SOURCE_DIR}")

# Fault campaign (label `faults`, docs/reliability.md): 5 % CAN frame loss (tc netem on vcan0,
# vcan's echo on so every reader loses the frames) against the same control loop. Guest time
# from the instruction count (scripts/hil-vm): the supervisor's 3-cycle limit is then about
# the bus, not about how busy the host is. Release build only (scripts/test runs it in its
# release stage with the real-time HIL tests): the ASan stage already runs hil_control.
if(AMR_SANITIZER STREQUAL "asan")
  return()
endif()
add_executable(test_hil_can_frame_loss test_hil_can_frame_loss.cpp)
set_target_properties(test_hil_can_frame_loss PROPERTIES RUNTIME_OUTPUT_DIRECTORY
                                                         ${CMAKE_BINARY_DIR}/tests)
target_link_libraries(test_hil_can_frame_loss PRIVATE amr_hal amr_test_support amr_warnings
                                                      GTest::gtest GTest::gtest_main)
add_dependencies(test_hil_can_frame_loss amr)
add_test(NAME hil_faults_can_frame_loss
         COMMAND ${CMAKE_SOURCE_DIR}/scripts/hil-vm --build-dir ${CMAKE_BINARY_DIR} --bins amr
                 $<TARGET_FILE:test_hil_can_frame_loss>)
set_tests_properties(hil_faults_can_frame_loss PROPERTIES LABELS "hil;faults" TIMEOUT 900
  RUN_SERIAL TRUE ENVIRONMENT
  "AMR_SOURCE_DIR=${CMAKE_SOURCE_DIR};AMR_HIL_ICOUNT=shift=0,sleep=off;AMR_HIL_VCAN_ECHO=1;AMR_HIL_TIMEOUT_S=840")
