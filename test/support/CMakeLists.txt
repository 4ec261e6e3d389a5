# Shared helpers for tests: temporary directories, source-tree paths, network namespaces,
# shell commands, child processes.
add_library(amr_test_support STATIC src/temp_dir.cpp src/netns.cpp src/run_command.cpp
                                    src/child_process.cpp)
target_include_directories(amr_test_support PUBLIC include)
target_link_libraries(amr_test_support PUBLIC amr_core PRIVATE amr_warnings)

# Counting replacements of the global allocation functions, for "no allocation" proofs (see
# alloc_counter.hpp). Kept out of amr_test_support: linking it changes operator new.
add_library(amr_test_alloc_counter STATIC src/alloc_counter.cpp src/malloc_wrap.cpp)
target_include_directories(amr_test_alloc_counter PUBLIC include)
target_link_libraries(amr_test_alloc_counter PRIVATE amr_warnings)
