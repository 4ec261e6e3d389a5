regions:
  - {id: middle, polygon: [[3.0, 0.0], [6.0, 0.0], [6.0, 1.0], [3.0, 1.0]], margin: 0.5}
