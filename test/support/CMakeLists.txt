# Shared helpers for tests: temporary directories, source-tree paths, network namespaces,
# shell commands, child processes, a headless Chromium over the DevTools protocol.
find_package(nlohmann_json REQUIRED)
add_library(amr_test_support STATIC src/temp_dir.cpp src/netns.cpp src/run_command.cpp
                                    src/child_process.cpp src/headless_browser.cpp src/gate_room.cpp)
target_include_directories(amr_test_support PUBLIC include)
# Public: headless_browser.hpp hands out nlohmann::json values.
target_link_libraries(amr_test_support PUBLIC amr_core nlohmann_json::nlohmann_json
                      PRIVATE amr_warnings)

# Counting replacements of the global allocation functions, for "no allocation" proofs (see
# alloc_counter.hpp). Kept out of amr_test_support: linking it changes operator new.
add_library(amr_test_alloc_counter STATIC src/alloc_counter.cpp src/malloc_wrap.cpp)
target_include_directories(amr_test_alloc_counter PUBLIC include)
target_link_libraries(amr_test_alloc_counter PRIVATE amr_warnings)
