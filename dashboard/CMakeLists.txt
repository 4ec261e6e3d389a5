# The site's browser dashboard (docs/dashboard.md): a read-only view of the server's topics and
# the robots' status and plans, served over HTTP (cpp-httplib) with a Server-Sent Events live
# channel, and the page's own files (web/), copied next to the binaries.
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
find_package(nlohmann_json 3 REQUIRED)

amr_add_module(dashboard DEPS amr_core amr_comm amr_traffic
               PRIVATE_LIBS PkgConfig::HTTPLIB nlohmann_json::nlohmann_json Threads::Threads)

# <build>/share/amr/dashboard next to <build>/bin (default_web_root()); an install mirrors it.
set(AMR_DASHBOARD_WEB_DIR ${CMAKE_BINARY_DIR}/share/amr/dashboard CACHE INTERNAL "")
file(GLOB web_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/web/*)
set(web_copies)
foreach(f IN LISTS web_files)
  get_filename_component(name ${f} NAME)
  add_custom_command(OUTPUT ${AMR_DASHBOARD_WEB_DIR}/${name}
                     COMMAND ${CMAKE_COMMAND} -E copy ${f} ${AMR_DASHBOARD_WEB_DIR}/${name}
                     DEPENDS ${f} VERBATIM)
  list(APPEND web_copies ${AMR_DASHBOARD_WEB_DIR}/${name})
endforeach()
add_custom_target(amr_dashboard_web ALL DEPENDS ${web_copies})
add_dependencies(amr_dashboard amr_dashboard_web)
install(DIRECTORY web/ DESTINATION share/amr/dashboard)
