# `amr tune` end to end: a two-set grid over a real scenario, ranked from the runs' metrics.
if(TARGET amr)
  find_package(nlohmann_json 3 REQUIRED)
  amr_add_test(test_tune SOURCES test_tune.cpp
               LIBS amr_config amr_test_support nlohmann_json::nlohmann_json LABELS integration
               TIMEOUT 600)
  if(TARGET test_tune)  # not in the tsan build, which keeps threaded tests only
    target_compile_definitions(test_tune PRIVATE AMR_TOOL="$<TARGET_FILE:amr>")
    add_dependencies(test_tune amr)
  endif()
endif()
