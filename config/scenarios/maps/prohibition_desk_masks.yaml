# amr mask --spec prohibition_desk_masks.yaml --prohibition prohibition_desk_keepout.yaml
# The desk's whole footprint is kept out; the lidar sees only its legs.
map: prohibition_desk.yaml
prohibition:
  - polygon: [[4.9, 2.9], [7.1, 2.9], [7.1, 5.1], [4.9, 5.1]]
