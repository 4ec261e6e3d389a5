# Shared helpers for tests: temporary directories, source-tree paths.
add_library(amr_test_support STATIC src/temp_dir.cpp src/netns.cpp)
target_include_directories(amr_test_support PUBLIC include)
target_link_libraries(amr_test_support PUBLIC amr_core PRIVATE amr_warnings)
