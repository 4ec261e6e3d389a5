#!/usr/bin/env python3
"""Writes the experiment worlds (map_server PGM + YAML) from rectangles.

Run from this folder: ./make_worlds.py. The masks are drawn over these maps by
`amr mask --spec <world>_masks.yaml ...` (see README.md in the scenarios folder).
"""

RES = 0.05


def world(name, width_m, height_m, boxes):
    w, h = round(width_m / RES), round(height_m / RES)
    img = [[254] * w for _ in range(h)]  # free
    t = 0.1  # outer walls
    rects = [(0, 0, width_m, t), (0, height_m - t, width_m, height_m),
             (0, 0, t, height_m), (width_m - t, 0, width_m, height_m)] + boxes
    for x0, y0, x1, y1 in rects:
        for cy in range(h):
            for cx in range(w):
                x, y = (cx + 0.5) * RES, (cy + 0.5) * RES
                if x0 <= x <= x1 and y0 <= y <= y1:
                    img[h - 1 - cy][cx] = 0  # occupied; image row 0 is the top
    with open(name + ".pgm", "wb") as f:
        f.write(b"P5\n%d %d\n255\n" % (w, h))
        f.write(bytes(v for row in img for v in row))
    with open(name + ".yaml", "w") as f:
        f.write(f"image: {name}.pgm\nmode: trinary\nresolution: {RES}\n"
                "origin: [0.0, 0.0, 0.0]\nnegate: 0\noccupied_thresh: 0.65\n"
                "free_thresh: 0.196\n")


def leg(x, y, s=0.1):
    return (x - s / 2, y - s / 2, x + s / 2, y + s / 2)


# 1. A 12 x 8 m room with a desk: the lidar sees only its four legs.
world("prohibition_desk", 12.0, 8.0,
      [leg(5.1, 3.1), leg(6.9, 3.1), leg(5.1, 4.9), leg(6.9, 4.9)])
# 2. Three boxes in the middle of a 14 x 8 m room.
world("lane_boxes", 14.0, 8.0,
      [(4.5, 3.5, 5.5, 4.5), (6.5, 3.5, 7.5, 4.5), (8.5, 3.5, 9.5, 4.5)])
# 3. An empty 12 x 6 m room for the head-on swap.
world("fleet_swap", 12.0, 6.0, [])
# 4. Two chambers joined by a corridor one robot wide (x 6..10, y 3.4..4.6).
world("narrow_path", 16.0, 8.0, [(6.0, 0.0, 10.0, 3.4), (6.0, 4.6, 10.0, 8.0)])
# 5. A U-shaped working area against the top wall, lined with boxes (x 6..8.5, y 5..8).
world("exclusive_area", 14.0, 8.0,
      [(5.4, 5.0, 6.0, 5.9), (5.4, 6.0, 6.0, 6.9), (5.4, 7.0, 6.0, 7.9),
       (8.5, 5.0, 9.1, 5.9), (8.5, 6.0, 9.1, 6.9), (8.5, 7.0, 9.1, 7.9)])
