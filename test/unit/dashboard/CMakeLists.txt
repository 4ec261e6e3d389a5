find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
find_package(nlohmann_json 3 REQUIRED)
amr_add_test(test_dashboard_site_view SOURCES test_site_view.cpp
             LIBS amr_dashboard nlohmann_json::nlohmann_json LABELS unit THREADED)
amr_add_test(test_dashboard_http SOURCES test_http_dashboard.cpp
             LIBS amr_dashboard amr_test_support PkgConfig::HTTPLIB nlohmann_json::nlohmann_json
             LABELS unit THREADED)
