amr_add_test(test_planning_global_planner SOURCES test_global_planner.cpp
             LIBS amr_planning amr_test_alloc_counter LABELS unit)
amr_add_test(test_planning_dwa SOURCES test_dwa_planner.cpp
             LIBS amr_planning amr_test_alloc_counter LABELS unit)
amr_add_test(test_planning_dwa_lanes SOURCES test_dwa_lanes.cpp LIBS amr_planning LABELS unit)
amr_add_test(test_planning_dwa_params_watcher SOURCES test_dwa_params_watcher.cpp
             LIBS amr_planning amr_test_support LABELS unit THREADED TIMEOUT 120)
amr_add_test(test_planning_recovery SOURCES test_recovery.cpp
             LIBS amr_planning amr_test_alloc_counter LABELS unit)
amr_add_test(test_planning_region_entry SOURCES test_region_entry.cpp
             LIBS amr_planning LABELS unit)
amr_add_test(test_planning_config SOURCES test_planning_config.cpp
             LIBS amr_planning amr_test_support LABELS unit)
