# Experiment 4 (paper, region filter): a corridor one robot wide between two chambers is a
# region. Both robots drive to diagonally opposite goals through it; B has the higher
# priority: B passes first, A waits at its wait point and follows.
name: narrow_path
world: maps/narrow_path.yaml
layers: [static, obstacle, fleet, region, inflation]
regions:
  - id: narrow
    polygon: [[6.0, 3.4], [10.0, 3.4], [10.0, 4.6], [6.0, 4.6]]
    margin: 0.5
    wait_points: [[4.3, 4.0], [11.7, 4.0]]
robot_defaults: { radius: 0.3, config: ../robot.yaml }
robots:
  - id: amr_a
    start: [2.0, 5.5, 0.0]
    priority: 1
    plan:
      - goto: [14.0, 2.5, 0.0]
  - id: amr_b
    start: [14.0, 5.5, 3.14159]
    priority: 2
    plan:
      - goto: [2.0, 2.5, 3.14159]
time_limit_s: 180
