amr_add_benchmark(bench_amcl SOURCES bench_amcl.cpp LIBS amr_localization)
if(TARGET bench_amcl)  # benchmarks are not built in the tsan configuration
  target_include_directories(bench_amcl PRIVATE ${CMAKE_SOURCE_DIR}/test/unit/localization)
endif()
