amr_add_test(test_robot_inbox SOURCES test_robot_inbox.cpp LIBS amr_robot LABELS unit THREADED)
amr_add_test(test_robot_node_threaded SOURCES test_robot_node_threaded.cpp LIBS amr_robot
             amr_test_support
             LABELS unit THREADED TIMEOUT 120)
amr_add_test(test_robot_operator_link SOURCES test_operator_link.cpp LIBS amr_robot
             LABELS unit)
amr_add_test(test_robot_threads SOURCES test_robot_threads.cpp LIBS amr_robot LABELS unit
             THREADED TIMEOUT 180)
amr_add_test(test_robot_listener_feed SOURCES test_robot_listener_feed.cpp LIBS amr_robot
             LABELS unit THREADED TIMEOUT 120)
amr_add_test(test_robot_localization SOURCES test_robot_localization.cpp LIBS amr_robot
             LABELS unit)
amr_add_test(test_robot_fleet_scale SOURCES test_robot_fleet_scale.cpp LIBS amr_robot
             LABELS unit)
amr_add_test(test_robot_known_fleet SOURCES test_known_fleet.cpp LIBS amr_robot LABELS unit)
# The ROS 2 face's robot side; the allocation counter proves the initial pose hand-over on the
# localization thread allocates nothing.
amr_add_test(test_robot_ros2_feed SOURCES test_ros2_feed.cpp LIBS amr_robot amr_test_alloc_counter
             LABELS unit THREADED TIMEOUT 60)
