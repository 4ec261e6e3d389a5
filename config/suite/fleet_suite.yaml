# The fleet suite (`amr suite`, scripts/fleet-suite; docs/fleet-suite.md): generated warehouse
# scenarios, 2 to 8 robots, every layout, with and without one-way lanes (with 90-degree corners
# in the loop), keep-out cells, exclusive regions with and without wait points, and the
# four-fold symmetric junction. Each entry is `amr scenario generate --layout L --robots N
# --seed S` plus feature overrides (lanes, keep_out, regions, wait_points: true / false; absent
# = the layout's default, see docs/fleet-suite.md). Names default to <layout>_<N>r_s<seed> plus
# a suffix per override. Changing this list changes the benchmark: keep old names meaning the
# same scenario.
scenarios:
  # Rack aisles: robots cross the aisles between the two end halls.
  - {layout: aisles, robots: 2, seed: 1}
  - {layout: aisles, robots: 3, seed: 2}
  - {layout: aisles, robots: 4, seed: 3}
  - {layout: aisles, robots: 6, seed: 3}
  - {layout: aisles, robots: 8, seed: 4}
  - {layout: aisles, robots: 4, seed: 5, lanes: true}
  - {layout: aisles, robots: 6, seed: 6, lanes: true}
  - {layout: aisles, robots: 4, seed: 7, regions: true}
  - {layout: aisles, robots: 5, seed: 8, regions: true, wait_points: true}
  - {layout: aisles, robots: 6, seed: 9, lanes: true, regions: true, wait_points: true}
  - {layout: aisles, robots: 3, seed: 10, keep_out: true}
  # One-way loop round a rack block (lanes with 90-degree corners, a keep-out cell).
  - {layout: loop, robots: 2, seed: 1}
  - {layout: loop, robots: 3, seed: 2}
  - {layout: loop, robots: 4, seed: 3}
  - {layout: loop, robots: 5, seed: 4}
  - {layout: loop, robots: 6, seed: 5}
  - {layout: loop, robots: 8, seed: 6}
  - {layout: loop, robots: 4, seed: 7, lanes: false}
  - {layout: loop, robots: 6, seed: 8, lanes: false}
  - {layout: loop, robots: 3, seed: 9, keep_out: false}
  # Four-way junction region; the hall and the missions are four-fold symmetric.
  - {layout: junction, robots: 2, seed: 1}
  - {layout: junction, robots: 4, seed: 2}
  - {layout: junction, robots: 4, seed: 3, wait_points: true}
  - {layout: junction, robots: 6, seed: 4}
  - {layout: junction, robots: 8, seed: 5}
  - {layout: junction, robots: 8, seed: 6, wait_points: true}
  - {layout: junction, robots: 4, seed: 7, regions: false}
  - {layout: junction, robots: 8, seed: 8, regions: false}
  # Two halls joined by a corridor region 0.9 + 0.1 * (seed % 4) m wide.
  - {layout: corridor, robots: 2, seed: 1}
  - {layout: corridor, robots: 3, seed: 4}
  - {layout: corridor, robots: 3, seed: 8, wait_points: true}
  - {layout: corridor, robots: 4, seed: 2}
  - {layout: corridor, robots: 4, seed: 6, wait_points: true}
  - {layout: corridor, robots: 5, seed: 3}
  - {layout: corridor, robots: 6, seed: 4, wait_points: true}
  - {layout: corridor, robots: 8, seed: 5}
  - {layout: corridor, robots: 8, seed: 7, wait_points: true}
  # One-way rack aisles, a keep-out cell, a door region to a side room with wait points.
  - {layout: mixed, robots: 3, seed: 1}
  - {layout: mixed, robots: 4, seed: 2}
  - {layout: mixed, robots: 5, seed: 3}
  - {layout: mixed, robots: 6, seed: 4}
  - {layout: mixed, robots: 8, seed: 5}
  - {layout: mixed, robots: 4, seed: 6, wait_points: false}
  - {layout: mixed, robots: 6, seed: 7, lanes: false}
