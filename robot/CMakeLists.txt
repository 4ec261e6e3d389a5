# The composition root of one robot: RobotNode wires wheel modules, control loop, AMCL,
# costmaps, region client, planners and the comm ports together (DESIGN.md, threads table).
amr_add_module(robot DEPS amr_control amr_localization amr_planning amr_costmap amr_traffic
               amr_comm amr_config amr_core)
