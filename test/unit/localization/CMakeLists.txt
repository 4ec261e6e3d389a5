amr_add_test(test_localization_amcl_tracking SOURCES test_amcl_tracking.cpp
             LIBS amr_localization LABELS unit TIMEOUT 120)
