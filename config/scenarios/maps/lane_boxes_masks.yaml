# amr mask --spec lane_boxes_masks.yaml --lane lane_boxes_lanes.yaml
# Behind the boxes (y > 4.5) traffic goes right (0 deg), in front of them (y < 3.5) left.
map: lane_boxes.yaml
lanes:
  - polygon: [[3.5, 4.5], [10.5, 4.5], [10.5, 7.9], [3.5, 7.9]]
    direction_deg: 0
  - polygon: [[3.5, 0.1], [10.5, 0.1], [10.5, 3.5], [3.5, 3.5]]
    direction_deg: 180
