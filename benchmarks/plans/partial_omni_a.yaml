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
  f: -0.734617114
  alpha: 0.324280369
  beta: 0.014387241
  gamma: 0.100443617
  delta: 0.0
  eta: 0.0
  tau: 0.424723986
robots:
- id: robot0
  shape: tri
  centroid: [25.0, -6.8]
  rotation_deg: 0.0
  edge_length_m: 7.5
  antenna_offsets_deg: [0.0]
  waypoints:
  - [21.25, -4.634936]
  - [28.75, -4.634936]
  - [25.0, -11.130127]
- id: robot1
  shape: tri
  centroid: [30.0, 3.0]
  rotation_deg: 180.0
  edge_length_m: 7.5
  antenna_offsets_deg: [0.0]
  waypoints:
  - [33.75, 0.834936]
  - [26.25, 0.834936]
  - [30.0, 7.330127]
- id: robot2
  shape: sq
  centroid: [13.0, 3.0]
  rotation_deg: 0.0
  edge_length_m: 9.0
  antenna_offsets_deg: [0.0]
  waypoints:
  - [8.5, 7.5]
  - [17.5, 7.5]
  - [17.5, -1.5]
  - [8.5, -1.5]
- id: robot3
  shape: hex
  centroid: [25.0, 17.5]
  rotation_deg: 30.0
  edge_length_m: 4.0
  antenna_offsets_deg: [0.0]
  waypoints:
  - [21.535898, 19.5]
  - [25.0, 21.5]
  - [28.464102, 19.5]
  - [28.464102, 15.5]
  - [25.0, 13.5]
  - [21.535898, 15.5]
seed: null
search: {method: hand-placed, script: benchmarks/make_partial_plans.py, placement: 'east: the west wing
    (x < 3) and the north band are far from every route'}
