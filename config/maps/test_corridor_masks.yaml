# amr mask --spec config/maps/test_corridor_masks.yaml --prohibition P.yaml --lane L.yaml
map: test_corridor.yaml
prohibition:
  - polygon: [[1.0, 2.8], [2.5, 2.8], [2.5, 4.0], [1.0, 4.0]]
lanes:
  - polygon: [[-0.9, 3.0], [8.9, 3.0], [8.9, 4.4], [-0.9, 4.4]]
    direction_deg: 0
  - polyline: [[8.9, 0.3], [-0.9, 0.3]]
    width: 1.0
