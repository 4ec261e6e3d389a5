# `amr jitter` end to end: the real loop body against the emulated modules, JSON contract.
if(TARGET amr)
  find_package(nlohmann_json 3 REQUIRED)
  amr_add_test(test_integration_jitter SOURCES test_jitter_cli.cpp
               LIBS amr_test_support nlohmann_json::nlohmann_json LABELS integration TIMEOUT 120)
  if(TARGET test_integration_jitter)  # not in the tsan build, which keeps threaded tests only
    target_compile_definitions(test_integration_jitter PRIVATE AMR_TOOL="$<TARGET_FILE:amr>")
    add_dependencies(test_integration_jitter amr)
  endif()
endif()
