# Traffic-server logic: region arbiter (tickets) and its journal, fleet relay, map and mask
# distribution, and the robot-side region client. No DDS here: comm/ and the composition roots
# carry these values over the wire, so every rule can be tested in-process.
amr_add_module(traffic DEPS amr_core amr_config)
