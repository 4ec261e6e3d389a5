# Two halls joined by one 1.2 m aisle through a rack block (x 7..13 m, y 3.4..4.6 m), and a
# walled pocket in the right hall (x 16..20 m, y 0..2.4 m) with no way in. The scenarios here
# are the robot behaviours of docs/fleet-suite.md in the smallest world that needs them.
image: two_halls.pgm
resolution: 0.05
origin: [0.0, 0.0, 0.0]
negate: 0
occupied_thresh: 0.65
free_thresh: 0.196
mode: trinary
