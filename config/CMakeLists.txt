# Typed configuration: YAML parsed once into structs with defaults, validated, passed by value.
# Depends on core only, so any module may take its section without a cycle.
amr_add_module(config DEPS amr_core PUBLIC_LIBS yaml-cpp)
