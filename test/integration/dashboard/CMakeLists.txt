# The dashboard in a real headless Chromium (test_support/headless_browser.hpp) against real
# processes over Fast DDS: an `amr sim --comm dds` run, and an amr-traffic-server with
# `amr dashboard` (operator actions, token, latency). Domains 160-169; private network
# namespace when root. The screenshots and the latency figures go to <build>/test-artifacts.
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
if(TARGET amr AND TARGET amr-traffic-server)
  amr_add_test(test_integration_dashboard_browser SOURCES test_dashboard_browser.cpp
               ${AMR_FASTDDS_SANITIZER_OPTIONS}
               LIBS amr_comm amr_traffic amr_test_support PkgConfig::HTTPLIB
               LABELS integration TIMEOUT 400 NO_GTEST_MAIN)
  if(TARGET test_integration_dashboard_browser)
    add_dependencies(test_integration_dashboard_browser amr amr-traffic-server amr_dashboard_web)
    target_include_directories(test_integration_dashboard_browser PRIVATE
                               ${CMAKE_SOURCE_DIR}/test/integration/comm_traffic)
    target_compile_definitions(test_integration_dashboard_browser PRIVATE
      AMR_TOOL="$<TARGET_FILE:amr>" AMR_TRAFFIC_SERVER="$<TARGET_FILE:amr-traffic-server>"
      AMR_ARTIFACT_DIR="${CMAKE_BINARY_DIR}/test-artifacts")
  endif()
endif()
