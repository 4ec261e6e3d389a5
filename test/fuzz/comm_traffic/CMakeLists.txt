# libFuzzer needs clang; the main builds use GCC. The ctest entry compiles the converters, the
# traffic server node and their modules with clang -fsanitize=fuzzer,address,undefined
# (run_fuzz.sh) and fuzzes the message handlers for 20 s.
if(AMR_SANITIZER STREQUAL "tsan")
  return()
endif()
add_test(NAME fuzz_comm_traffic_message_handlers
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzz.sh ${CMAKE_SOURCE_DIR}
                 ${CMAKE_BINARY_DIR}/fuzz/comm_traffic 20)
set_tests_properties(fuzz_comm_traffic_message_handlers PROPERTIES LABELS "fuzz" TIMEOUT 900)
