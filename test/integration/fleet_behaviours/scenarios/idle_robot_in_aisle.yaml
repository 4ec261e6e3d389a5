# amr_a finishes its mission in the middle of the only aisle and stands there idle; amr_b then
# needs to cross to the right hall. The idle robot has to make way (and come back), or amr_b
# waits for ever: its live route is blocked, the static one is not.
name: idle_robot_in_aisle
world: two_halls.yaml
layers: [static, obstacle, inflation, fleet]
robot_defaults: { radius: 0.3, config: ../../../../config/robot.yaml }
robots:
  - id: amr_a
    start: [3.0, 2.0, 0.0]
    plan:
      - goto: [10.0, 4.0, 0.0]
  - id: amr_b
    start: [3.0, 6.5, 0.0]
    plan:
      - dwell: 25.0
      - goto: [17.0, 5.0, 0.0]
time_limit_s: 200
