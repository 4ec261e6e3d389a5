# Sanitizers apply to every target of the build tree, third-party code we compile included.
if(AMR_SANITIZER STREQUAL "asan")
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
elseif(AMR_SANITIZER STREQUAL "tsan")
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
elseif(NOT AMR_SANITIZER STREQUAL "none")
  message(FATAL_ERROR "AMR_SANITIZER must be none, asan or tsan (got '${AMR_SANITIZER}')")
endif()
