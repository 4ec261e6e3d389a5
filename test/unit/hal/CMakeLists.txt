amr_add_test(test_hal_virtual_can_bus SOURCES test_virtual_can_bus.cpp
             LIBS amr_hal amr_test_alloc_counter LABELS unit)
amr_add_test(test_hal_virtual_can_bus_threaded SOURCES test_virtual_can_bus_threaded.cpp
             LIBS amr_hal LABELS unit THREADED TIMEOUT 120)
amr_add_test(test_hal_socket_can_bus SOURCES test_socket_can_bus.cpp LIBS amr_hal LABELS unit)
