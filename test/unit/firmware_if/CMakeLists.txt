amr_add_test(test_firmware_if_codec SOURCES test_canopen_codec.cpp LIBS amr_firmware_if
             LABELS unit)
amr_add_test(test_firmware_if_driver SOURCES test_wheel_module_driver.cpp
             LIBS amr_firmware_if amr_test_alloc_counter LABELS unit)
amr_add_test(test_firmware_if_emulator SOURCES test_emulator.cpp LIBS amr_firmware_if
             LABELS unit)
amr_add_test(test_firmware_if_driver_threaded SOURCES test_driver_threaded.cpp
             LIBS amr_firmware_if LABELS unit THREADED TIMEOUT 120)
amr_add_test(test_firmware_if_driver_disable SOURCES test_driver_disable.cpp LIBS amr_firmware_if
             LABELS unit)
