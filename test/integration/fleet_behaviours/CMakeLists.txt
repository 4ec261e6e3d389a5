# The fleet behaviours of issue 15 (docs/fleet-suite.md "Behaviours"), each in the smallest
# world that needs it (scenarios/), through `amr sim` in lockstep and judged by metrics.json.
# Each fails without its behaviour: the robots deadlock, or a goal is given up or waited for.
if(TARGET amr)
  find_package(nlohmann_json 3 REQUIRED)
  amr_add_test(test_fleet_behaviours SOURCES test_fleet_behaviours.cpp
               LIBS amr_test_support nlohmann_json::nlohmann_json LABELS integration)
  if(TARGET test_fleet_behaviours)  # not in the tsan build, which keeps threaded tests only
    target_compile_definitions(test_fleet_behaviours PRIVATE AMR_TOOL="$<TARGET_FILE:amr>")
    add_dependencies(test_fleet_behaviours amr)
    set_tests_properties(test_fleet_behaviours PROPERTIES DISABLED TRUE)
    foreach(t IdleRobotInAisleMakesWay HeadOnInAisleOneBacksOut UnreachableGoalFailsAtOnce)
      add_test(NAME fleet_behaviour_${t}
               COMMAND test_fleet_behaviours --gtest_filter=FleetBehaviours.${t})
      set_tests_properties(fleet_behaviour_${t} PROPERTIES LABELS integration TIMEOUT 600
                           ENVIRONMENT "AMR_SOURCE_DIR=${CMAKE_SOURCE_DIR}")
    endforeach()
  endif()
endif()
