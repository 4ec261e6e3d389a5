# The fleet simulator: scenarios, world, metrics, pictures. Robots run on the real code paths.
find_package(nlohmann_json 3 REQUIRED)
amr_add_module(sim DEPS amr_config amr_core PRIVATE_LIBS nlohmann_json::nlohmann_json)
