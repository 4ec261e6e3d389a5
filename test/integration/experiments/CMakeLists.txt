# The paper's five experiments (and the two A/B runs) through `amr sim`, each its own ctest
# asserting on metrics.json; plus lockstep determinism and one run over real Fast DDS.
if(TARGET amr)
  find_package(nlohmann_json 3 REQUIRED)
  amr_add_test(test_experiments SOURCES test_experiments.cpp NO_GTEST_MAIN
               LIBS amr_test_support nlohmann_json::nlohmann_json LABELS integration)
  if(TARGET test_experiments)  # not in the tsan build, which keeps threaded tests only
    target_compile_definitions(test_experiments PRIVATE AMR_TOOL="$<TARGET_FILE:amr>")
    add_dependencies(test_experiments amr)
    # One ctest per experiment, so they run in parallel and fail by name.
    set_tests_properties(test_experiments PROPERTIES DISABLED TRUE)
    foreach(t ProhibitionDesk ProhibitionDeskNoFilter LaneBoxes FleetSwap FleetSwapLidarOnly
              NarrowPath ExclusiveArea LockstepIsDeterministic FleetSwapOverDds
              BadScenarioIsRejectedWithFileAndKey)
      add_test(NAME experiment_${t} COMMAND test_experiments --gtest_filter=Experiments.${t})
      set_tests_properties(experiment_${t} PROPERTIES LABELS integration TIMEOUT 600
                           ENVIRONMENT "AMR_SOURCE_DIR=${CMAKE_SOURCE_DIR}")
    endforeach()
  endif()
endif()
