# Experiment 2 (paper, lane filter): three boxes in the middle, a one-way lane on each side
# (behind the boxes to the right, in front of them to the left). Each robot's straight line
# runs against a lane; both go round the boxes the lane's way.
name: lane_boxes
world: maps/lane_boxes.yaml
lane_mask: maps/lane_boxes_lanes.yaml
layers: [static, obstacle, lane, fleet, inflation]
robot_defaults: { radius: 0.3, config: ../robot.yaml }
robots:
  - id: amr_a
    start: [1.5, 2.0, 0.0]
    plan:
      - goto: [12.5, 2.0, 0.0]
  - id: amr_b
    start: [12.5, 6.0, 3.14159]
    plan:
      - goto: [1.5, 6.0, 3.14159]
time_limit_s: 150
