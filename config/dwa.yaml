# DWA local planner parameters (names as Nav2 DWB / ROS dwa_local_planner). Same keys as the
# `dwa:` section of robot.yaml (a copied `dwa:` section works too). amrd re-reads this file
# when it changes or on SIGHUP; an invalid edit is reported and the running values stay.
max_vel_x: 0.5
min_vel_x: 0.0
max_vel_theta: 1.0
min_speed_theta: 0.0
acc_lim_x: 2.5
decel_lim_x: 2.5
acc_lim_theta: 3.2
decel_lim_theta: 3.2
vx_samples: 20
vth_samples: 20
sim_time: 1.7
sim_granularity: 0.025
controller_frequency: 10.0
xy_goal_tolerance: 0.25
yaw_goal_tolerance: 0.25
angular_sim_granularity: 0.1  # [rad]
trans_stopped_velocity: 0.05  # [m/s]
forward_point_distance: 0.325 # [m] alignment critics look this far ahead
oscillation_reset_dist: 0.05  # [m]
oscillation_reset_angle: 0.2  # [rad]
forward_prune_distance: 2.0  # [m] local goal this far along the plan
critics:
  obstacle_scale: 0.02
  path_distance_bias: 32.0
  path_align_scale: 32.0
  goal_distance_bias: 24.0
  goal_align_scale: 24.0
  oscillation_scale: 1.0
  prefer_forward_scale: 5.0
  rotate_to_goal_scale: 32.0
