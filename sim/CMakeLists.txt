# The fleet simulator: scenarios, world, physics, lidar, metrics, pictures. Robots run on the
# real code paths (RobotNode, DriveController, the wheel-module driver and emulator on a
# VirtualCanBus); only the world, the motors' physics and the lidar are simulated.
find_package(nlohmann_json 3 REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgcodecs imgproc videoio)
amr_add_module(sim DEPS amr_robot amr_planning amr_traffic amr_firmware_if amr_hal amr_costmap
               amr_localization amr_comm amr_config amr_core
               PRIVATE_LIBS nlohmann_json::nlohmann_json ${OpenCV_LIBS})
target_include_directories(amr_sim SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
