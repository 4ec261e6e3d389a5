# amr_a's first goal lies in the walled pocket: free, but no route reaches it on the static
# map. It fails at once with that reason, and the robot goes on with its next step.
name: unreachable_goal
world: two_halls.yaml
layers: [static, obstacle, inflation, fleet]
robot_defaults: { radius: 0.3, config: ../../../../config/robot.yaml }
robots:
  - id: amr_a
    start: [3.0, 4.0, 0.0]
    plan:
      - goto: [18.0, 1.2, 0.0]
      - goto: [17.0, 6.0, 0.0]
time_limit_s: 120
