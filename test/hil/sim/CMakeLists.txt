# HIL on SocketCAN vcan0 + vcan1: the multi-process simulator (`amr sim --world-only`), a real
# traffic server and two amrd processes, Fast DDS on the VM's loopback. Through scripts/hil-vm
# like test/hil/amrd; the scenario files travel into the VM with AMR_HIL_FILES.
# Release build only (label hil_realtime; scripts/test runs it from build/): two robots and
# their world in a QEMU guest without KVM must keep the control loop's CAN deadlines, which
# sanitizer builds are several times too slow for. The code they run is covered under ASan by
# the unit tests (launch files, goal sequencer, operator port) and by test/hil/amrd.
# Guest time follows the guest's instruction count (AMR_HIL_ICOUNT, scripts/hil-vm): with the
# host's clock, a loaded host once made these runs lose TPDOs and modules and fail; now load
# only makes them take longer on the wall clock (hence the long timeouts).
# The fault campaign (test_hil_faults, label `faults`, docs/reliability.md) runs the same
# fleet and kills or disturbs its processes; test_hil_network_faults puts the server in a
# network namespace of its own behind a veth pair (network profile) and disturbs that link
# with netem.
if(AMR_SANITIZER STREQUAL "asan" OR AMR_SANITIZER STREQUAL "tsan")
  return()
endif()
if(NOT TARGET amrd OR NOT TARGET amr)
  return()
endif()
find_package(nlohmann_json 3 REQUIRED)
# The fleet of processes both tests start (world, server, robots) and the ticket-log reader.
add_library(amr_hil_world_only_fleet STATIC world_only_fleet.cpp)
target_include_directories(amr_hil_world_only_fleet PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(amr_hil_world_only_fleet
  PUBLIC amr_core amr_test_support nlohmann_json::nlohmann_json GTest::gtest
  PRIVATE amr_hal amr_traffic amr_config amr_warnings)
add_dependencies(amr_hil_world_only_fleet amr amrd amr-traffic-server)

add_executable(test_hil_world_only test_hil_world_only.cpp)
add_executable(test_hil_faults test_hil_faults.cpp)
add_executable(test_hil_network_faults test_hil_network_faults.cpp)
foreach(t test_hil_world_only test_hil_faults test_hil_network_faults)
  set_target_properties(${t} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  target_link_libraries(${t} PRIVATE amr_hil_world_only_fleet amr_hal amr_traffic
                        amr_firmware_if amr_warnings GTest::gtest GTest::gtest_main)
endforeach()
set(scenarios ${CMAKE_SOURCE_DIR}/config/scenarios)
set(hil_files ${CMAKE_SOURCE_DIR}/config/robot.yaml)
foreach(s fleet_swap narrow_path)
  list(APPEND hil_files ${scenarios}/${s}.yaml ${scenarios}/maps/${s}.yaml
                        ${scenarios}/maps/${s}.pgm)
endforeach()
list(JOIN hil_files " " hil_files)
# shift=0: one guest instruction per guest ns, the fastest guest icount offers (the work of a
# guest second is fixed, so the wall time hardly depends on the shift; a larger shift only
# leaves the guest less headroom). sleep=off: idle guest time costs no wall time.
set(hil_env "AMR_SOURCE_DIR=${CMAKE_SOURCE_DIR};AMR_HIL_FILES=${hil_files};AMR_HIL_MEM_MB=4096;AMR_HIL_ICOUNT=shift=0,sleep=off;AMR_HIL_TIMEOUT_S=1740")
# One VM per scenario and per fault, so they fail by name.
foreach(s narrow_path fleet_swap)
  add_test(NAME hil_world_only_${s}
           COMMAND ${CMAKE_SOURCE_DIR}/scripts/hil-vm --build-dir ${CMAKE_BINARY_DIR}
                   --bins "amr amrd amr-traffic-server" $<TARGET_FILE:test_hil_world_only>)
  set_tests_properties(hil_world_only_${s} PROPERTIES LABELS "hil;hil_realtime" TIMEOUT 1800
    RUN_SERIAL TRUE ENVIRONMENT "${hil_env};GTEST_FILTER=Scenarios/HilWorldOnly.*/${s}")
endforeach()
foreach(f ServerKilledWhileARegionIsHeldRestartsFromItsJournal
          AmrdKilledInsideARegionStopsItsWheelsAndTheRegionStaysBlocked)
  add_test(NAME hil_faults_${f}
           COMMAND ${CMAKE_SOURCE_DIR}/scripts/hil-vm --build-dir ${CMAKE_BINARY_DIR}
                   --bins "amr amrd amr-traffic-server" $<TARGET_FILE:test_hil_faults>)
  set_tests_properties(hil_faults_${f} PROPERTIES LABELS "hil;faults" TIMEOUT 1800
    RUN_SERIAL TRUE ENVIRONMENT "${hil_env};GTEST_FILTER=HilFaults.${f}")
endforeach()
# The network rows: the server behind a veth with netem (the guest's veth, sch_netem, ip, tc).
foreach(f LossAndDelayBetweenRobotsAndServer PartitionWhileARegionIsHeldAndAnotherRobotWaits)
  add_test(NAME hil_faults_network_${f}
           COMMAND ${CMAKE_SOURCE_DIR}/scripts/hil-vm --build-dir ${CMAKE_BINARY_DIR}
                   --bins "amr amrd amr-traffic-server" $<TARGET_FILE:test_hil_network_faults>)
  set_tests_properties(hil_faults_network_${f} PROPERTIES LABELS "hil;faults" TIMEOUT 1800
    RUN_SERIAL TRUE ENVIRONMENT "${hil_env};GTEST_FILTER=HilNetworkFaults.${f}")
endforeach()
