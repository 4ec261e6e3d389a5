# Experiment 3, A/B run: the same swap with lidar only (no fleet layer), reported beside it.
name: fleet_swap_lidar_only
world: maps/fleet_swap.yaml
layers: [static, obstacle, inflation]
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
