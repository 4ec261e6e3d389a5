# Two robots meet head-on in the only aisle, which is one robot wide, and no region guards it:
# one of them has to back out into a passing place in its hall, or neither moves again.
name: head_on_in_aisle
world: two_halls.yaml
layers: [static, obstacle, inflation, fleet]
robot_defaults: { radius: 0.3, config: ../../../../config/robot.yaml }
robots:
  - id: amr_a
    start: [3.0, 4.0, 0.0]
    plan:
      - goto: [17.0, 4.0, 0.0]
  - id: amr_b
    start: [17.0, 4.0, 3.14159]
    plan:
      - goto: [3.0, 4.0, 3.14159]
time_limit_s: 240
