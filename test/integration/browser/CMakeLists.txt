# The headless Chromium test helper against a real Chromium (skipped where none is installed):
# waiting, evaluation, exceptions, screenshots, page errors and a clean shutdown.
find_package(nlohmann_json 3 REQUIRED)
amr_add_test(test_integration_headless_browser SOURCES test_headless_browser.cpp
             LIBS amr_test_support nlohmann_json::nlohmann_json LABELS integration TIMEOUT 120)
