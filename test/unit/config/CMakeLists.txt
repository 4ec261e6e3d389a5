amr_add_test(test_config_yaml_reader SOURCES test_yaml_reader.cpp
             LIBS amr_config amr_test_support LABELS unit)
amr_add_test(test_config_robot SOURCES test_robot_config.cpp
             LIBS amr_config amr_test_support LABELS unit)
amr_add_test(test_config_regions SOURCES test_regions_config.cpp
             LIBS amr_config amr_test_support LABELS unit)
amr_add_test(test_config_dwa_overrides SOURCES test_dwa_overrides.cpp
             LIBS amr_config amr_test_support LABELS unit)
amr_add_test(test_config_ros2 SOURCES test_ros2_config.cpp
             LIBS amr_config amr_test_support LABELS unit)
