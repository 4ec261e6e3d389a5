amr_add_test(test_control_diff_drive SOURCES test_diff_drive.cpp test_odometry.cpp
             LIBS amr_control LABELS unit)
amr_add_test(test_control_twist_limiter SOURCES test_twist_limiter.cpp LIBS amr_control LABELS unit)
amr_add_test(test_control_safety SOURCES test_safety_supervisor.cpp LIBS amr_control LABELS unit)
amr_add_test(test_control_timing SOURCES test_timing_stats.cpp test_periodic_loop.cpp
             LIBS amr_control LABELS unit THREADED)
amr_add_test(test_control_no_alloc SOURCES test_no_allocation.cpp
             LIBS amr_control amr_test_alloc_counter LABELS unit)
amr_add_test(test_control_drive_controller SOURCES test_drive_controller.cpp
             LIBS amr_control LABELS unit)
amr_add_test(test_control_loop_no_alloc SOURCES test_control_loop_no_alloc.cpp
             LIBS amr_control amr_test_alloc_counter LABELS unit)
amr_add_test(test_control_drive_controller_threaded SOURCES test_drive_controller_threaded.cpp
             LIBS amr_control LABELS unit THREADED TIMEOUT 120)
amr_add_test(test_control_event_log SOURCES test_control_event_log.cpp
             LIBS amr_control amr_test_alloc_counter LABELS unit)
amr_add_test(test_control_event_log_threaded SOURCES test_control_event_log.cpp
             LIBS amr_control amr_test_alloc_counter LABELS unit THREADED
             ARGS --gtest_filter=*Threaded*)
