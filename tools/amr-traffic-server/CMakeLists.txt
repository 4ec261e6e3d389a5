# amr-traffic-server: wires traffic/ (arbiter, relay, distribution) to comm/ (DDS ports).
# The node is a library of its own so the integration tests can drive it in-process too.
add_library(amr_traffic_server_node STATIC server_node.cpp ticket_log.cpp)
target_include_directories(amr_traffic_server_node PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(amr_traffic_server_node PUBLIC amr_traffic amr_comm PRIVATE amr_warnings)

add_executable(amr-traffic-server main.cpp)
if(NOT AMR_SANITIZER STREQUAL "none")
  target_sources(amr-traffic-server PRIVATE ${AMR_FASTDDS_SANITIZER_OPTIONS})
endif()
target_link_libraries(amr-traffic-server PRIVATE amr_traffic_server_node amr_costmap amr_warnings)
