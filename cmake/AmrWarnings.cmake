# Warnings are errors for our own code; third-party headers come in as SYSTEM.
add_library(amr_warnings INTERFACE)
target_compile_options(amr_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wconversion -Wshadow -Werror)
