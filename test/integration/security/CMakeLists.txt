# DDS Security: documents and the ticket identity rule (unit), a secure site between real
# processes (integration, domains 50-59), the comm_traffic hand-over test re-run with security
# on, and the raw Fast DDS latency with and without security (same run).

# `amr keystore` built on its own: the same sources as in the amr tool belt, without linking
# every module, so these tests build quickly.
add_executable(security_keystore_cli ${CMAKE_SOURCE_DIR}/tools/amr/main.cpp
               ${CMAKE_SOURCE_DIR}/tools/amr/command_registry.cpp
               ${CMAKE_SOURCE_DIR}/tools/amr/args.cpp ${CMAKE_SOURCE_DIR}/tools/amr/cmd_keystore.cpp)
target_include_directories(security_keystore_cli PRIVATE ${CMAKE_SOURCE_DIR}/tools/amr)
target_link_libraries(security_keystore_cli PRIVATE amr_comm amr_warnings)
set_target_properties(security_keystore_cli PROPERTIES RUNTIME_OUTPUT_DIRECTORY
                                                       ${CMAKE_BINARY_DIR}/tests)

add_executable(security_secure_peer secure_peer.cpp
               ${AMR_FASTDDS_SANITIZER_OPTIONS})
target_link_libraries(security_secure_peer PRIVATE amr_comm amr_traffic amr_warnings)
set_target_properties(security_secure_peer PROPERTIES RUNTIME_OUTPUT_DIRECTORY
                                                      ${CMAKE_BINARY_DIR}/tests)

amr_add_test(test_security_documents SOURCES test_security_documents.cpp
             LIBS amr_comm amr_traffic amr_test_support LABELS unit TIMEOUT 30)

# Not THREADED: child processes use the uninstrumented libfastrtps (see comm_traffic).
amr_add_test(test_integration_security SOURCES test_security.cpp
             LIBS amr_traffic amr_test_support LABELS integration TIMEOUT 90)
if(TARGET test_integration_security)
  target_include_directories(test_integration_security PRIVATE
                             ${CMAKE_SOURCE_DIR}/test/integration/comm_traffic)
  add_dependencies(test_integration_security security_secure_peer security_keystore_cli
                   amr-traffic-server amrd)
  target_compile_definitions(test_integration_security PRIVATE
    AMR_AMRD="$<TARGET_FILE:amrd>"
    AMR_SECURE_PEER="$<TARGET_FILE:security_secure_peer>"
    AMR_TOOL="$<TARGET_FILE:security_keystore_cli>"
    AMR_TRAFFIC_SERVER="$<TARGET_FILE:amr-traffic-server>")
endif()

amr_add_test(test_security_latency SOURCES test_security_latency.cpp
             ${AMR_FASTDDS_SANITIZER_OPTIONS}
             LIBS amr_comm amr_test_support LABELS integration TIMEOUT 60)
if(TARGET test_security_latency)
  add_dependencies(test_security_latency security_keystore_cli)
  target_compile_definitions(test_security_latency PRIVATE
    AMR_TOOL="$<TARGET_FILE:security_keystore_cli>")
endif()

# The region hand-over test of the comm issue, unchanged, with security on: a keystore with the
# identities it uses, and AMR_SECURE_KEYSTORE switching every participant of the run to it.
if(TARGET test_integration_comm_traffic)
  set(secure_keystore ${CMAKE_BINARY_DIR}/security_keystore)
  add_test(NAME security_keystore_for_comm_traffic
           COMMAND sh -c "rm -rf '${secure_keystore}' && k='$<TARGET_FILE:security_keystore_cli>' && $k keystore init '${secure_keystore}' && $k keystore add-server '${secure_keystore}' && for r in amr_a amr_b amr_c amr_w; do $k keystore add '${secure_keystore}' $r || exit 1; done")
  set_tests_properties(security_keystore_for_comm_traffic PROPERTIES
                       FIXTURES_SETUP security_keystore LABELS integration TIMEOUT 60)
  add_test(NAME test_integration_comm_traffic_secure
           COMMAND test_integration_comm_traffic
                   --gtest_filter=ServerFixture.ContestedRegionGoesToHigherPriorityThenHandsOverAndPosesAreRelayed:ServerFixture.WithARelayRadiusEachRobotHearsItsNeighboursOnItsOwnFleetTopic:ServerFixture.WithRepliesPerRobotOnlyTheRobotAskingReadsItsReplies)
  set_tests_properties(test_integration_comm_traffic_secure PROPERTIES
                       FIXTURES_REQUIRED security_keystore LABELS integration TIMEOUT 120
                       ENVIRONMENT "AMR_SECURE_KEYSTORE=${secure_keystore};AMR_SOURCE_DIR=${CMAKE_SOURCE_DIR}")
  add_dependencies(test_integration_comm_traffic security_keystore_cli)
endif()
