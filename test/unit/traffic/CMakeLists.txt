amr_add_test(test_traffic_arbiter
             SOURCES test_region_arbiter.cpp test_region_arbiter_denials.cpp
                     test_region_arbiter_leases.cpp test_arbiter_journal.cpp
                     test_region_arbiter_restart.cpp
             LIBS amr_traffic amr_test_support LABELS unit)
amr_add_test(test_traffic_arbiter_randomized SOURCES test_arbiter_randomized.cpp
             LIBS amr_traffic LABELS unit)
amr_add_test(test_traffic_region_client SOURCES test_region_client.cpp test_region_contention.cpp
             test_region_client_restart.cpp test_region_client_route.cpp
             LIBS amr_traffic LABELS unit)
amr_add_test(test_traffic_support SOURCES test_traffic_support.cpp
             LIBS amr_traffic amr_test_support LABELS unit THREADED)
