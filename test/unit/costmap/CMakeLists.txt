amr_add_test(test_costmap_map_io SOURCES test_map_io.cpp test_mask_render.cpp
             LIBS amr_costmap amr_test_support LABELS unit)
amr_add_test(test_costmap_layers SOURCES test_layers.cpp test_lane_layer.cpp
             LIBS amr_costmap amr_test_support LABELS unit)
amr_add_test(test_costmap_layer_order SOURCES test_layer_order.cpp
             LIBS amr_costmap amr_test_support LABELS unit)
amr_add_test(test_costmap_layered SOURCES test_layered_costmap.cpp
             LIBS amr_costmap amr_test_support LABELS unit)
amr_add_test(test_costmap_bad_input SOURCES test_bad_input.cpp
             LIBS amr_costmap amr_test_support LABELS unit)
amr_add_test(test_costmap_no_alloc SOURCES test_no_alloc.cpp
             LIBS amr_costmap amr_test_alloc_counter LABELS unit)
amr_add_test(test_costmap_threads SOURCES test_threads.cpp
             LIBS amr_costmap LABELS unit THREADED TIMEOUT 120)
