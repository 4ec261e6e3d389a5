# Experiment 1 (paper, prohibition filter): one robot crosses a room with a desk whose four
# legs are all the lidar sees. The prohibition mask keeps the whole desk footprint out.
name: prohibition_desk
world: maps/prohibition_desk.yaml
prohibition_mask: maps/prohibition_desk_keepout.yaml
layers: [static, obstacle, prohibition, fleet, inflation]
robot_defaults: { radius: 0.3, config: ../robot.yaml }
robots:
  - id: amr_a
    start: [1.5, 4.0, 0.0]
    plan:
      - goto: [10.5, 4.0, 0.0]
time_limit_s: 90
