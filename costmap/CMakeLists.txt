# Layered costmap: Layer API, the seven layers, LayeredCostmap, lock-free input ports and
# snapshot publication, map_server file I/O. Core types only: never DDS (DESIGN.md).
find_package(OpenCV REQUIRED COMPONENTS core imgcodecs imgproc)
amr_add_module(costmap DEPS amr_core amr_config PRIVATE_LIBS ${OpenCV_LIBS})
target_include_directories(amr_costmap SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
