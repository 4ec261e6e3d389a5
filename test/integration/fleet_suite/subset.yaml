# The fleet suite's fixed subset for the test suite (test_fleet_suite_subset): entries of
# config/suite/fleet_suite.yaml (same names, same scenarios) chosen to cover lanes with corners
# and a keep-out (loop), an exclusive region (junction, four-fold symmetric) and a corridor
# region, in under 3 minutes wall on a 2-core machine.
scenarios:
  - {layout: junction, robots: 2, seed: 1}
  - {layout: corridor, robots: 2, seed: 1}
  - {layout: loop, robots: 2, seed: 1}
