# Formatting and naming are part of the test suite, so a change cannot land without them.
find_program(CLANG_FORMAT clang-format)
find_program(CLANG_TIDY clang-tidy)
if(CLANG_FORMAT AND CLANG_TIDY AND NOT AMR_SANITIZER STREQUAL "tsan")
  add_test(NAME lint COMMAND ${CMAKE_SOURCE_DIR}/scripts/lint ${CMAKE_BINARY_DIR})
  set_tests_properties(lint PROPERTIES LABELS lint TIMEOUT 1500)
endif()
