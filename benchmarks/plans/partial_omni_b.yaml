version: 1
generator: {package: emitter-patrol, version: 0.1.0}
map:
  boundary:
  - [-9.0, -4.0]
  - [17.0, -4.0]
  - [17.0, -10.0]
  - [23.0, -12.0]
  - [29.0, -12.0]
  - [35.0, -9.0]
  - [35.0, 12.0]
  - [29.0, 12.0]
  - [29.0, 22.0]
  - [21.0, 22.0]
  - [21.0, 14.0]
  - [3.0, 14.0]
  - [3.0, 8.0]
  - [-9.0, 8.0]
  obstacles: []
  geo_origin: {lat: 51.4545, lon: -2.5879, alt: 10.0, yaw_deg: 0.0}
sensing: {antenna: omni, gain_dbi: 0.0, sensing_range_m: 9.582588, threshold_dbm: -30.0, theta_min_deg: 15.0}
objective:
  weights: [2.0, 1.0, 1.0, 0.25]
  f: -0.734334166
  alpha: 0.311300347
  beta: 0.007728527
  gamma: 0.119461999
  delta: 0.0
  eta: 0.0
  tau: 0.430762346
robots:
- id: robot0
  shape: sq
  centroid: [-3.0, 2.0]
  rotation_deg: 0.0
  edge_length_m: 8.0
  antenna_offsets_deg: [0.0]
  waypoints:
  - [-7.0, 6.0]
  - [1.0, 6.0]
  - [1.0, -2.0]
  - [-7.0, -2.0]
- id: robot1
  shape: tri
  centroid: [9.0, 1.0]
  rotation_deg: 0.0
  edge_length_m: 7.5
  antenna_offsets_deg: [0.0]
  waypoints:
  - [5.25, 3.165064]
  - [12.75, 3.165064]
  - [9.0, -3.330127]
- id: robot2
  shape: hex
  centroid: [12.0, 9.0]
  rotation_deg: 30.0
  edge_length_m: 4.0
  antenna_offsets_deg: [0.0]
  waypoints:
  - [8.535898, 11.0]
  - [12.0, 13.0]
  - [15.464102, 11.0]
  - [15.464102, 7.0]
  - [12.0, 5.0]
  - [8.535898, 7.0]
- id: robot3
  shape: tri
  centroid: [20.0, 5.0]
  rotation_deg: 180.0
  edge_length_m: 7.5
  antenna_offsets_deg: [0.0]
  waypoints:
  - [23.75, 2.834936]
  - [16.25, 2.834936]
  - [20.0, 9.330127]
seed: null
search: {method: hand-placed, script: benchmarks/make_partial_plans.py, placement: 'west: the south-east
    bay, the east side and the north tower are far from every route'}
