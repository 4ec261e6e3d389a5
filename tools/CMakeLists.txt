# The executables. `amr` is one binary with subcommands: each tools/amr/cmd_<name>.cpp
# registers itself (compiled into the executable, so static registration survives linking).
# Each executable links only what it uses; the amr tool belt links every module that exists.
file(GLOB amr_commands CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/amr/cmd_*.cpp)
# Parts of a command too big for its one file live in amr/<command>/.
file(GLOB amr_command_parts CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/amr/*/*.cpp)
add_executable(amr amr/main.cpp amr/command_registry.cpp amr/args.cpp ${amr_commands}
                   ${amr_command_parts})
target_include_directories(amr PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/amr)
find_package(nlohmann_json 3 REQUIRED)
target_link_libraries(amr PRIVATE amr_warnings nlohmann_json::nlohmann_json)
# `amr sim` runs the real traffic server node in-process (tools/amr-traffic-server).
target_link_libraries(amr PRIVATE amr_traffic_server_node)
if(NOT AMR_SANITIZER STREQUAL "none")
  target_sources(amr PRIVATE ${AMR_FASTDDS_SANITIZER_OPTIONS})
endif()
# `amr latency` draws its histogram PNG with OpenCV (the costmap links it privately).
find_package(OpenCV REQUIRED COMPONENTS core imgcodecs imgproc)
target_include_directories(amr SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(amr PRIVATE ${OpenCV_LIBS})
foreach(module IN LISTS AMR_MODULES)
  if(TARGET amr_${module} AND NOT module STREQUAL "tools")
    target_link_libraries(amr PRIVATE amr_${module})
  endif()
endforeach()

# Other executables (amrd, amr-traffic-server, ...) live in tools/<name>/ with a CMakeLists.txt.
file(GLOB tool_dirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir IN LISTS tool_dirs)
  if(IS_DIRECTORY ${dir} AND EXISTS ${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()

# `cmake --install build --prefix P`: the executables in P/bin, the dashboard's page in
# P/share/amr/dashboard (dashboard/CMakeLists.txt), where the binaries look for it.
install(TARGETS amr RUNTIME DESTINATION bin)
foreach(exe amrd amr-traffic-server)
  if(TARGET ${exe})
    install(TARGETS ${exe} RUNTIME DESTINATION bin)
  endif()
endforeach()
