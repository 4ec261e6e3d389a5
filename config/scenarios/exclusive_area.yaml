# Experiment 5 (paper, region filter): a U-shaped working area lined with boxes against the
# wall is a region. Both robots must work in it; B (higher priority) enters and works while
# A waits outside; after B leaves, A enters and works.
name: exclusive_area
world: maps/exclusive_area.yaml
layers: [static, obstacle, fleet, region, inflation]
regions:
  - id: work_area
    polygon: [[6.0, 5.0], [8.5, 5.0], [8.5, 7.9], [6.0, 7.9]]
    margin: 0.5
    wait_points: [[4.0, 3.0], [10.5, 3.0]]
robot_defaults: { radius: 0.3, config: ../robot.yaml }
robots:
  - id: amr_a
    start: [2.0, 2.0, 0.0]
    priority: 1
    plan:
      - goto: [7.25, 6.6, 1.5708]
      - dwell: 5.0
      - goto: [2.0, 2.0, 3.14159]
  - id: amr_b
    start: [12.5, 2.0, 3.14159]
    priority: 2
    plan:
      - goto: [7.25, 6.6, 1.5708]
      - dwell: 5.0
      - goto: [12.5, 2.0, 0.0]
time_limit_s: 180
