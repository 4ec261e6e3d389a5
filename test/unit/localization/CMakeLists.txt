# Localization: unit tests of the pieces, end-to-end accuracy on simulated scans, failure
# paths, and the no-allocation proof. sim_fixture.hpp builds the test map, lidar and odometry.
amr_add_test(test_localization_ray_caster SOURCES test_ray_caster.cpp
             LIBS amr_localization LABELS unit)
amr_add_test(test_localization_likelihood_field SOURCES test_likelihood_field.cpp
             LIBS amr_localization LABELS unit)
amr_add_test(test_localization_motion_model SOURCES test_motion_model.cpp
             LIBS amr_localization LABELS unit)
amr_add_test(test_localization_pose_histogram SOURCES test_pose_histogram.cpp
             LIBS amr_localization LABELS unit)
amr_add_test(test_localization_beam_selection SOURCES test_beam_selection.cpp
             LIBS amr_localization LABELS unit)
amr_add_test(test_localization_amcl_tracking SOURCES test_amcl_tracking.cpp
             LIBS amr_localization LABELS unit TIMEOUT 120)
amr_add_test(test_localization_amcl_warehouse SOURCES test_amcl_warehouse.cpp
             LIBS amr_localization LABELS unit TIMEOUT 300)
amr_add_test(test_localization_amcl_health SOURCES test_amcl_health.cpp
             LIBS amr_localization LABELS unit TIMEOUT 120)
amr_add_test(test_localization_fleet_exclusion SOURCES test_fleet_exclusion.cpp
             LIBS amr_localization LABELS unit)
amr_add_test(test_localization_amcl_bad_input SOURCES test_amcl_bad_input.cpp
             LIBS amr_localization LABELS unit)
amr_add_test(test_localization_amcl_config SOURCES test_amcl_config.cpp
             LIBS amr_localization amr_test_support LABELS unit)
amr_add_test(test_localization_amcl_no_alloc SOURCES test_amcl_no_alloc.cpp
             LIBS amr_localization amr_test_alloc_counter LABELS unit)
if(TARGET test_localization_amcl_no_alloc)
  target_link_options(test_localization_amcl_no_alloc PRIVATE
                      -Wl,--wrap=malloc -Wl,--wrap=calloc -Wl,--wrap=realloc)
endif()
amr_add_test(test_localization_amcl_filter SOURCES test_amcl_filter.cpp
             LIBS amr_localization LABELS unit)
