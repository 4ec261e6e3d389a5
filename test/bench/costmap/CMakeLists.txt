amr_add_benchmark(bench_costmap SOURCES bench_costmap.cpp LIBS amr_costmap)
