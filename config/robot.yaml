# Robot configuration read by amrd at start-up. Units are in the key names or noted.
# Every key is optional; the values shown are the defaults. Unknown keys are errors.

can:
  interface: can0
  bitrate_bps: 500000          # set with `ip link set can0 type can bitrate 500000`
  left_node_id: 1
  right_node_id: 2
  heartbeat_producer_ms: 100   # written to each module's 0x1017
  heartbeat_consumer_ms: 300   # 0x1016: a module quick-stops when the master is silent this long
  boot_timeout_s: 5.0
  sdo_timeout_s: 0.1
  profile_acceleration: 2000   # 0x6083, module velocity unit per second
  profile_deceleration: 3000   # 0x6084
  abort_connection_option: 3   # 0x6007: 3 = quick stop on heartbeat / RPDO loss

wheels:
  radius_m: 0.08
  track_width_m: 0.45
  gear_ratio: 20.0
  encoder_counts_per_rev: 4096  # per motor revolution
  velocity_unit: rpm            # rpm | 0.1rpm | counts_per_s
  max_wheel_speed_rad_s: 20.0
  left_inverted: false
  right_inverted: true

control:
  rate_hz: 100.0
  rt_priority: 80
  cpu_affinity: -1
  lock_memory: true
  cmd_timeout_s: 0.5
  tpdo_miss_limit: 3
  max_vel_x: 1.0
  min_vel_x: -0.3
  max_vel_theta: 1.5
  acc_lim_x: 1.0
  decel_lim_x: 1.5
  acc_lim_theta: 3.0
  decel_lim_theta: 4.0
  jerk_lim_x: 0.0               # 0 = no jerk limit

amcl:                           # nav2_amcl names; defaults for a wheel-odometry diff drive in
                                # a warehouse (docs/localization.md "Defaults"); identical to
                                # the compiled-in defaults (config::AmclConfig)
  alpha1: 0.05                  # rotation noise from rotation (nav2: 0.2)
  alpha2: 0.02                  # rotation noise from translation (nav2: 0.2)
  alpha3: 0.02                  # translation noise from translation (nav2: 0.2)
  alpha4: 0.02                  # translation noise from rotation (nav2: 0.2)
  alpha5: 0.2                   # omni only
  min_particles: 500
  max_particles: 2000
  pf_err: 0.05
  pf_z: 0.99
  z_hit: 0.5
  z_rand: 0.5
  z_short: 0.05
  z_max: 0.05
  lambda_short: 0.1
  sigma_hit: 0.1                # [m] (nav2: 0.2)
  laser_likelihood_max_dist: 2.0
  laser_max_range: 100.0
  laser_min_range: -1.0
  max_beams: 60
  laser_model_type: likelihood_field_prob   # product of the beams (nav2 default: likelihood_field)
  do_beamskip: true             # drop beams on unmapped obstacles (nav2 default: false)
  beam_skip_distance: 0.5       # [m]
  beam_skip_threshold: 0.3
  beam_skip_error_threshold: 0.9
  resample_interval: 1
  recovery_alpha_slow: 0.0      # no random injection: it finds symmetric twins
  recovery_alpha_fast: 0.0
  update_min_d: 0.25
  update_min_a: 0.2
  odom_jump_max_d: 1.0          # not in nav2_amcl: a bigger odometry step is a reset [m]
  odom_jump_max_a: 1.0          # [rad]
  fleet_exclusion_margin: 0.1   # [m] not in nav2: other robots' discs grown by this
  health_max_std_xy: 0.15       # [m] "uncertain" above this position standard deviation
  health_max_std_yaw: 0.1       # [rad]
  health_min_explained_fraction: 0.8  # beams the map explains at the estimate, at least
  health_explained_distance: 0.15     # [m] "explained": ends this close to a mapped obstacle
  health_min_cluster_weight: 0.5      # share of the best hypothesis, at least
  health_clear_updates: 3       # good updates in a row before "uncertain" clears

costmap:
  # Order-free: the master is the maximum of the layers, and inflation always grows the body
  # obstacles (static, obstacle, prohibition). The lane filter is in the master; the DWA
  # applies its rule along each trajectory's own direction instead.
  layers: [static, obstacle, inflation, prohibition, lane, fleet, region]
  robot_radius_m: 0.3
  footprint_padding_m: 0.05      # planned-with and announced footprint = radius + this
  local_width_m: 10.0
  local_height_m: 10.0
  local_resolution_m: 0.05
  max_compose_rate_hz: 50.0
  tick_rate_hz: 10.0             # compose without new input (stale fleet poses fade)
  rt_priority: 0                 # SCHED_FIFO for amrd's local costmap thread where permitted;
                                 # 0 = normal scheduling; else below control.rt_priority
  track_unknown: true
  obstacle: { max_obstacle_range_m: 2.5, raytrace_max_range_m: 3.0 }
  inflation: { inflation_radius_m: 0.55, cost_scaling_factor: 3.0 }
  prohibition: { cost: 254 }
  lane: { forward_cos: 0.4, backward_cos: -0.4, cost_with: 0, cost_across: 128,
          cost_against: 254, yaw_step_rad: 0.05 }
  fleet:
    stale_timeout_s: 1.0         # a robot's pose older than this starts to fade out
    fade_s: 1.0                  # its costs decrease to 0 over this, then it is removed
    inflation_radius_m: 0.6
    cost_scaling_factor: 5.0

dwa:                            # names as Nav2 DWB / dwa_local_planner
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

planning:                       # global planner (names as ROS global_planner), regions, recovery
  neutral_cost: 50.0
  cost_factor: 3.0
  lethal_cost: 253              # cells at or above are not traversable
  allow_unknown: true
  unknown_cost: 128
  lane_aware: true              # lane rule per edge direction (paper, Algorithm 1)
  smooth_path: true
  region_policy: stop           # stop | avoid: what to do with a region the robot does not hold
  region_stop_distance_m: 0.3
  ticket_request_distance_m: 1.0
  stop_tolerance_m: 0.15
  goal_tolerance_m: 1.0         # a blocked goal (a robot on it): plan to a free cell this close
  goal_timeout_s: 0.0           # per-goal deadline; 0 = none: a blocked route is waited out
  progress_checker:             # Nav2 SimpleProgressChecker: no progress -> recovery
    required_movement_radius_m: 0.5
    movement_time_allowance_s: 10.0
  # max_tries: recovery steps before the robot settles into waiting (wait, re-plan, back up
  # now and then); a goal fails only when unreachable on the static map or past its deadline.
  recovery: { max_tries: 3, rotate_angle_rad: 1.57, rotate_speed_rad_s: 0.5,
              backup_distance_m: 0.25, backup_speed_m_s: 0.1, wait_s: 3.0,
              blocked_lookahead_m: 3.0 }

comm:
  domain_id: 0
  transport: local              # local (shared memory + 127.0.0.1) | network
  interfaces: []
  discovery_server: ""
  secure: false                 # DDS Security (docs/security.md): authentication, access control
  keystore: ""                  # with secure: `amr keystore init` directory (absolute, or from cwd)
  ros2:                         # the ROS 2 face (docs/ros2.md): rviz2, ros2 topic, ROS 2 lidar drivers
    enabled: false              # on: ROS 2 types on ROS 2 names; our own scan moves to /amr/<robot>/scan
    namespace: "/{robot}"       # {robot} = this robot's id: /amr_a/odom, /amr_a/local_costmap/costmap
    map_frame: map
    odom_frame: "{robot}/odom"
    base_frame: "{robot}/base_link"
    costmap_rate_hz: 1.0        # local and global costmap, each only when it changed; 0 = never
    tf_rate_hz: 10.0            # odom and /tf (map -> odom -> base_link); sent by the 10 Hz planning thread: more is 10 Hz
    scan_mount: [0.0, 0.0, 0.0] # [m, m, rad] lidar on the base, unless /tf_static names its frame
