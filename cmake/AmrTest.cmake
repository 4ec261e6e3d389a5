# amr_add_test(<name> SOURCES ... LIBS ... LABELS unit|integration|hil [THREADED]
#              [TIMEOUT s] [NO_GTEST_MAIN])
#
# Every test is one GoogleTest binary registered as one ctest entry with labels.
# THREADED marks concurrency tests: the tsan build compiles and runs only those.
function(amr_add_test name)
  cmake_parse_arguments(ARG "THREADED;NO_GTEST_MAIN" "TIMEOUT" "SOURCES;LIBS;LABELS;ARGS" ${ARGN})
  if(AMR_SANITIZER STREQUAL "tsan" AND NOT ARG_THREADED)
    return()
  endif()
  if(NOT ARG_LABELS)
    message(FATAL_ERROR "amr_add_test(${name}): LABELS is required")
  endif()
  add_executable(${name} ${ARG_SOURCES})
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  if(ARG_NO_GTEST_MAIN)
    target_link_libraries(${name} PRIVATE ${ARG_LIBS} amr_warnings GTest::gtest GTest::gmock)
  else()
    target_link_libraries(${name} PRIVATE ${ARG_LIBS} amr_warnings GTest::gtest GTest::gmock
                                          GTest::gtest_main)
  endif()
  add_test(NAME ${name} COMMAND ${name} ${ARG_ARGS})
  set(labels ${ARG_LABELS})
  if(ARG_THREADED)
    list(APPEND labels threaded)
    add_dependencies(amr_threaded_tests ${name})
  endif()
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 300)
  endif()
  set_tests_properties(${name} PROPERTIES LABELS "${labels}" TIMEOUT ${ARG_TIMEOUT}
                       ENVIRONMENT "AMR_SOURCE_DIR=${CMAKE_SOURCE_DIR}")
endfunction()

# amr_add_benchmark(<name> SOURCES ... LIBS ...): Google Benchmark binary in bin/,
# registered with label bench (not run by default) and a short smoke run.
function(amr_add_benchmark name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  if(NOT AMR_BUILD_BENCHMARKS OR AMR_SANITIZER STREQUAL "tsan")
    return()
  endif()
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} amr_warnings benchmark::benchmark)
  if(AMR_BUILD_TESTS)
    add_test(NAME ${name} COMMAND ${name} --benchmark_format=json
                                          --benchmark_out=${CMAKE_BINARY_DIR}/${name}.json)
    set_tests_properties(${name} PROPERTIES LABELS bench TIMEOUT 900)
  endif()
endfunction()
