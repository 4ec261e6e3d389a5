# The real amr-traffic-server process over real Fast DDS: `amr latency` end to end and the
# server serving real map_server files (bit-exact in another process, live reload).
# Not THREADED: under TSan the processes halt on reports from inside the uninstrumented
# libfastrtps (see comm_traffic); ASan + UBSan cover them.
if(NOT TARGET amr OR NOT TARGET amr-traffic-server OR NOT TARGET amrd)
  return()
endif()
find_package(nlohmann_json 3 REQUIRED)
amr_add_test(test_integration_latency_cli SOURCES test_latency_cli.cpp
             LIBS amr_test_support nlohmann_json::nlohmann_json
             LABELS integration TIMEOUT 450 NO_GTEST_MAIN)
# Alone: the measured paths are timing paths.
if(TARGET test_integration_latency_cli)
  set_tests_properties(test_integration_latency_cli PROPERTIES RUN_SERIAL TRUE)
  add_dependencies(test_integration_latency_cli amrd)  # --robot amrd
  target_compile_definitions(test_integration_latency_cli PRIVATE AMR_AMRD="$<TARGET_FILE:amrd>")
endif()
# `amr fleet-load`: the 10-robot smoke of the scale benchmark (docs/scale.md).
amr_add_test(test_integration_fleet_load_cli SOURCES test_fleet_load_cli.cpp
             LIBS amr_test_support nlohmann_json::nlohmann_json
             LABELS integration TIMEOUT 300 NO_GTEST_MAIN)
amr_add_test(test_integration_server_files SOURCES test_server_files.cpp
             LIBS amr_costmap amr_traffic amr_test_support
             LABELS integration TIMEOUT 300 NO_GTEST_MAIN)
foreach(test_target test_integration_latency_cli test_integration_fleet_load_cli
                    test_integration_server_files)
  if(TARGET ${test_target})  # the tsan build keeps threaded tests only
    add_dependencies(${test_target} amr amr-traffic-server)
    target_compile_definitions(${test_target} PRIVATE
      AMR_TOOL="$<TARGET_FILE:amr>"
      AMR_TRAFFIC_SERVER="$<TARGET_FILE:amr-traffic-server>")
  endif()
endforeach()
if(TARGET test_integration_server_files)
  add_dependencies(test_integration_server_files comm_traffic_robot_process)
  target_include_directories(test_integration_server_files PRIVATE
                             ${CMAKE_SOURCE_DIR}/test/integration/comm_traffic)
  target_compile_definitions(test_integration_server_files PRIVATE
    AMR_ROBOT_PROCESS="$<TARGET_FILE:comm_traffic_robot_process>")
endif()
