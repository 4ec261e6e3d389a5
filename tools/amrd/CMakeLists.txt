# amrd: the robot daemon. One RobotNode on its threads, Fast DDS to the traffic server and the
# operators, wheel modules over SocketCAN (or emulated on a VirtualCanBus: --can virtual).
add_executable(amrd main.cpp costmap_probe.cpp daemon_options.cpp robot_daemon.cpp shutdown.cpp
                    ${CMAKE_CURRENT_SOURCE_DIR}/../amr/args.cpp)
target_include_directories(amrd PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}
                                        ${CMAKE_CURRENT_SOURCE_DIR}/../amr)
if(NOT AMR_SANITIZER STREQUAL "none")
  target_sources(amrd PRIVATE ${AMR_FASTDDS_SANITIZER_OPTIONS})
endif()
target_link_libraries(amrd PRIVATE amr_robot amr_comm amr_firmware_if amr_hal amr_config
                                    amr_warnings)
