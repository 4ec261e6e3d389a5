amr_add_test(test_robot_inbox SOURCES test_robot_inbox.cpp LIBS amr_robot LABELS unit THREADED)
