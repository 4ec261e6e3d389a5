# Experiment 3 (paper, fleet layer): two robots swap places head-on. Each sees the other in
# its costmap through the server's /multi_robot relay, not only by lidar.
name: fleet_swap
world: maps/fleet_swap.yaml
layers: [static, obstacle, fleet, inflation]
robot_defaults: { radius: 0.3, config: ../robot.yaml }
robots:
  - id: amr_a
    start: [2.0, 3.0, 0.0]
    plan:
      - goto: [10.0, 3.0, 0.0]
  - id: amr_b
    start: [10.0, 3.0, 3.14159]
    plan:
      - goto: [2.0, 3.0, 3.14159]
time_limit_s: 120
