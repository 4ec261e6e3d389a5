cmake_minimum_required(VERSION 3.25)
project(amr VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

# none | asan (AddressSanitizer + UBSan) | tsan (ThreadSanitizer)
set(AMR_SANITIZER "none" CACHE STRING "Sanitizer build: none, asan or tsan")
set_property(CACHE AMR_SANITIZER PROPERTY STRINGS none asan tsan)
option(AMR_BUILD_TESTS "Build the test suite" ON)
option(AMR_BUILD_BENCHMARKS "Build the Google Benchmark binaries" ON)

include(cmake/AmrWarnings.cmake)
include(cmake/AmrSanitizers.cmake)
include(cmake/AmrModule.cmake)
include(cmake/AmrTest.cmake)

find_package(Threads REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)

if(AMR_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_custom_target(amr_threaded_tests)
endif()
if(AMR_BUILD_BENCHMARKS AND NOT AMR_SANITIZER STREQUAL "tsan")
  find_package(benchmark REQUIRED)
endif()

# Modules in dependency order (DESIGN.md: dependencies only point downward).
# A folder joins the build as soon as it has a CMakeLists.txt.
set(AMR_MODULES core config hal firmware_if control localization costmap planning
                comm traffic robot sim dashboard tools)
foreach(module IN LISTS AMR_MODULES)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()

if(AMR_BUILD_TESTS)
  add_subdirectory(test)
endif()
