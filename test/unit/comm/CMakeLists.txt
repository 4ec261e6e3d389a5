# test_topics_qos.cpp creates a participant: the Fast DDS sanitizer defaults apply.
amr_add_test(test_comm_converters SOURCES test_converters.cpp test_topics_qos.cpp
             test_robot_ops.cpp test_guarded_type.cpp ${AMR_FASTDDS_SANITIZER_OPTIONS}
             LIBS amr_comm LABELS unit)
# Raw bytes under the real type names (test/integration/wire_faults/raw_writer.hpp).
amr_add_test(test_comm_malformed_reader SOURCES test_malformed_reader.cpp
             ${AMR_FASTDDS_SANITIZER_OPTIONS}
             LIBS amr_comm LABELS unit THREADED TIMEOUT 60)
if(TARGET test_comm_malformed_reader)
  target_include_directories(test_comm_malformed_reader PRIVATE
                             ${CMAKE_SOURCE_DIR}/test/integration/wire_faults)
endif()
amr_add_test(test_comm_port_contract SOURCES test_port_contract.cpp ${AMR_FASTDDS_SANITIZER_OPTIONS}
             LIBS amr_comm LABELS unit THREADED TIMEOUT 120)
amr_add_test(test_comm_wire_rejections SOURCES test_wire_rejections.cpp ${AMR_FASTDDS_SANITIZER_OPTIONS}
             LIBS amr_comm LABELS unit THREADED TIMEOUT 60)
# Not THREADED: the races TSan reports here are inside libfastrtps (not instrumented), between
# its own threads; our side of the probe is single-threaded. ASan + UBSan still run it.
amr_add_test(test_comm_raw_latency SOURCES test_raw_latency.cpp ${AMR_FASTDDS_SANITIZER_OPTIONS}
             LIBS amr_comm LABELS unit TIMEOUT 60)
amr_add_test(test_comm_operator_port SOURCES test_operator_port.cpp ${AMR_FASTDDS_SANITIZER_OPTIONS}
             LIBS amr_comm LABELS unit TIMEOUT 60)
# The traffic server's ROS 2 face: converter values (map_server, Nav2 filters, rviz2 markers)
# and plain Fast DDS readers of the ROS 2 types (domain ids 30..39: test_ros2_site_face_dds.cpp).
# Two binaries: the converters read real map files through OpenCV (GDAL's own locks inside,
# which ThreadSanitizer reports as an inversion in that uninstrumented library) and have no
# threads of ours; the DDS half is the threaded one.
amr_add_test(test_comm_ros2_site_face SOURCES test_ros2_site_face.cpp
             LIBS amr_comm amr_costmap amr_test_support LABELS unit)
amr_add_test(test_comm_ros2_site_face_dds SOURCES test_ros2_site_face_dds.cpp
             ${AMR_FASTDDS_SANITIZER_OPTIONS}
             LIBS amr_comm amr_costmap amr_test_support LABELS unit THREADED TIMEOUT 120)
foreach(face_test test_comm_ros2_site_face test_comm_ros2_site_face_dds)
  if(TARGET ${face_test})
    target_include_directories(${face_test} PRIVATE ${CMAKE_SOURCE_DIR}/comm/src)
  endif()
endforeach()
# The robot's ROS 2 face: its messages (comm/src/ros2_robot_convert.hpp, private), then the
# port with the face on against a plain eProsima participant (domain ids 20..27).
amr_add_test(test_comm_ros2_robot_convert SOURCES test_ros2_robot_convert.cpp LIBS amr_comm
             LABELS unit)
if(TARGET test_comm_ros2_robot_convert)
  target_include_directories(test_comm_ros2_robot_convert PRIVATE ${CMAKE_SOURCE_DIR}/comm/src)
endif()
amr_add_test(test_comm_ros2_robot_face SOURCES test_ros2_robot_face.cpp
             ${AMR_FASTDDS_SANITIZER_OPTIONS} LIBS amr_comm LABELS unit THREADED TIMEOUT 90)
