# libFuzzer needs clang; the main builds use GCC. The ctest entry compiles the decoder sources
# with clang -fsanitize=fuzzer,address,undefined (run_fuzz.sh) and fuzzes for 20 s.
if(AMR_SANITIZER STREQUAL "tsan")
  return()
endif()
add_test(NAME fuzz_firmware_if_frames
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzz.sh ${CMAKE_SOURCE_DIR}
                 ${CMAKE_BINARY_DIR}/fuzz/firmware_if 20)
set_tests_properties(fuzz_firmware_if_frames PROPERTIES LABELS "fuzz" TIMEOUT 900)
