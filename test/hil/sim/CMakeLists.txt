# HIL on SocketCAN vcan0 + vcan1: the multi-process simulator (`amr sim --world-only`), a real
# traffic server and two amrd processes, Fast DDS on the VM's loopback. Through scripts/hil-vm
# like test/hil/amrd; the scenario files travel into the VM with AMR_HIL_FILES.
# Release build only (label hil_realtime; scripts/test runs it from build/): two robots and
# their world in a QEMU guest without KVM must keep the control loop's CAN deadlines in real
# time, which the release build just does on this 2-core machine (a run with other work on
# the host lost TPDOs and modules); sanitizer builds are several times slower. The code they
# run is covered under ASan by the unit tests (launch files, goal sequencer, operator port)
# and by test/hil/amrd (amrd on vcan).
if(AMR_SANITIZER STREQUAL "asan" OR AMR_SANITIZER STREQUAL "tsan")
  return()
endif()
if(NOT TARGET amrd OR NOT TARGET amr)
  return()
endif()
find_package(nlohmann_json 3 REQUIRED)
add_executable(test_hil_world_only test_hil_world_only.cpp)
set_target_properties(test_hil_world_only PROPERTIES RUNTIME_OUTPUT_DIRECTORY
                                                     ${CMAKE_BINARY_DIR}/tests)
target_link_libraries(test_hil_world_only PRIVATE amr_hal amr_traffic amr_test_support
                      amr_warnings nlohmann_json::nlohmann_json GTest::gtest GTest::gtest_main)
add_dependencies(test_hil_world_only amr amrd amr-traffic-server)
set(scenarios ${CMAKE_SOURCE_DIR}/config/scenarios)
set(hil_files ${CMAKE_SOURCE_DIR}/config/robot.yaml)
foreach(s fleet_swap narrow_path)
  list(APPEND hil_files ${scenarios}/${s}.yaml ${scenarios}/maps/${s}.yaml
                        ${scenarios}/maps/${s}.pgm)
endforeach()
list(JOIN hil_files " " hil_files)
# One VM per scenario, so they fail by name.
foreach(s narrow_path fleet_swap)
  add_test(NAME hil_world_only_${s}
           COMMAND ${CMAKE_SOURCE_DIR}/scripts/hil-vm --build-dir ${CMAKE_BINARY_DIR}
                   --bins "amr amrd amr-traffic-server" $<TARGET_FILE:test_hil_world_only>)
  set_tests_properties(hil_world_only_${s} PROPERTIES LABELS "hil;hil_realtime" TIMEOUT 900
    RUN_SERIAL TRUE
    ENVIRONMENT "AMR_SOURCE_DIR=${CMAKE_SOURCE_DIR};GTEST_FILTER=Scenarios/HilWorldOnly.*/${s};AMR_HIL_FILES=${hil_files};AMR_HIL_TIMEOUT_S=840;AMR_HIL_MEM_MB=4096")
endforeach()
