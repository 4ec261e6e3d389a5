# Experiment 1, A/B run: the same room without the prohibition filter (the mask is still
# published, the robot does not use it): its path passes under the desk.
name: prohibition_desk_nofilter
world: maps/prohibition_desk.yaml
prohibition_mask: maps/prohibition_desk_keepout.yaml
layers: [static, obstacle, fleet, inflation]
robot_defaults: { radius: 0.3, config: ../robot.yaml }
robots:
  - id: amr_a
    start: [1.5, 4.0, 0.0]
    plan:
      - goto: [10.5, 4.0, 0.0]
time_limit_s: 90
