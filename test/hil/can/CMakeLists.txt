# HIL on SocketCAN vcan0: the driver (`amr can`) and two emulated wheel modules
# (`amr wheel-emu`) run as separate processes; candump records the trace the test checks.
# The ctest entry goes through scripts/hil-vm, which runs natively on a kernel with vcan and
# otherwise boots a Debian kernel in qemu with this build tree's binaries (ASan ones included).
# Never skipped: without vcan and without qemu the entry fails with hil-vm's message.
if(AMR_SANITIZER STREQUAL "tsan")
  return()  # the tsan build runs threaded unit tests only
endif()
add_executable(test_hil_can test_hil_can.cpp)
set_target_properties(test_hil_can PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
target_link_libraries(test_hil_can PRIVATE amr_firmware_if amr_test_support amr_warnings
                                           GTest::gtest GTest::gtest_main)
add_dependencies(test_hil_can amr)
add_test(NAME hil_can
         COMMAND ${CMAKE_SOURCE_DIR}/scripts/hil-vm --build-dir ${CMAKE_BINARY_DIR} --bins amr
                 $<TARGET_FILE:test_hil_can>)
# RUN_SERIAL: the stop-within-300-ms property is wall-clock; a TCG VM sharing two cores with
# the fuzzer and lint stalls for tens of milliseconds (CI saw 319 ms that way).
set_tests_properties(hil_can PROPERTIES LABELS "hil" TIMEOUT 480 RUN_SERIAL TRUE
                     ENVIRONMENT "AMR_SOURCE_DIR=${CMAKE_SOURCE_DIR}")
