# The fleet suite (docs/fleet-suite.md). A fixed subset runs with the tests (labels integration
# and fleet_suite; scripts/test runs it from the release build, since nine lockstep runs under
# ASan would take most of the CI budget); the full suite is a benchmark (label bench, not in
# scripts/test): `ctest --preset release -L bench -R fleet_suite_full` or scripts/fleet-suite.
if(TARGET amr)
  find_package(nlohmann_json 3 REQUIRED)
  amr_add_test(test_fleet_suite_subset SOURCES test_fleet_suite_subset.cpp
               LIBS amr_test_support nlohmann_json::nlohmann_json LABELS integration fleet_suite
               TIMEOUT 600)
  if(TARGET test_fleet_suite_subset)
    target_compile_definitions(test_fleet_suite_subset PRIVATE AMR_TOOL="$<TARGET_FILE:amr>")
    add_dependencies(test_fleet_suite_subset amr)
  endif()
  add_test(NAME fleet_suite_full
           COMMAND $<TARGET_FILE:amr> suite --out ${CMAKE_BINARY_DIR}/fleet-suite --jobs 2
                   --list ${CMAKE_SOURCE_DIR}/config/suite/fleet_suite.yaml
                   --robot-config ${CMAKE_SOURCE_DIR}/config/robot.yaml)
  set_tests_properties(fleet_suite_full PROPERTIES LABELS bench TIMEOUT 7200)
endif()
