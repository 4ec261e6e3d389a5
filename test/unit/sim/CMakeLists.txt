amr_add_test(test_sim_scenario SOURCES test_scenario.cpp LIBS amr_sim amr_test_support LABELS unit)
amr_add_test(test_sim_metrics SOURCES test_metrics.cpp LIBS amr_sim LABELS unit)
amr_add_test(test_sim_lockstep SOURCES test_lockstep.cpp test_disc_body.cpp LIBS amr_sim LABELS unit)
amr_add_test(test_sim_lidar SOURCES test_lidar.cpp LIBS amr_sim LABELS unit)
amr_add_test(test_sim_goal_sequencer SOURCES test_goal_sequencer.cpp LIBS amr_sim LABELS unit)
amr_add_test(test_sim_launch_files SOURCES test_launch_files.cpp LIBS amr_sim amr_test_support
             LABELS unit)
amr_add_test(test_sim_scenario_generator SOURCES test_scenario_generator.cpp
             LIBS amr_sim amr_test_support LABELS unit)
amr_add_test(test_sim_scenario_check SOURCES test_scenario_check.cpp LIBS amr_sim amr_test_support
             LABELS unit)
find_package(nlohmann_json 3 REQUIRED)
amr_add_test(test_sim_fleet_suite SOURCES test_fleet_suite.cpp
             LIBS amr_sim amr_test_support nlohmann_json::nlohmann_json LABELS unit)
