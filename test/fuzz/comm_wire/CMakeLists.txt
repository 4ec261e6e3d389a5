# libFuzzer needs clang; the main builds use GCC. The ctest entry compiles the comm module,
# the traffic server node and their dependencies with clang -fsanitize=fuzzer,address,undefined
# (run_fuzz.sh) and feeds 100000 raw payloads through every topic's deserializer and handler.
if(AMR_SANITIZER STREQUAL "tsan")
  return()
endif()
add_test(NAME fuzz_comm_wire_raw_payloads
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzz.sh ${CMAKE_SOURCE_DIR}
                 ${CMAKE_BINARY_DIR}/fuzz/comm_wire 100000)
set_tests_properties(fuzz_comm_wire_raw_payloads PROPERTIES LABELS "fuzz" TIMEOUT 1200)
