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
sensing: {antenna: directional, gain_dbi: 8.0, sensing_range_m: 24.070372, threshold_dbm: -30.0, theta_min_deg: 15.0}
objective:
  weights: [2.0, 1.0, 1.0, 0.25]
  f: -0.367696658
  alpha: 0.100164349
  beta: 0.288185529
  gamma: 0.330553489
  delta: 0.5
  eta: 0.0
  tau: 0.430717838
robots:
- id: robot0
  shape: tri
  centroid: [-7.0, 5.0]
  rotation_deg: 180.0
  edge_length_m: 3.0
  antenna_offsets_deg: [30.0, -30.0]
  waypoints:
  - [-5.5, 4.133975]
  - [-8.5, 4.133975]
  - [-7.0, 6.732051]
- id: robot1
  shape: tri
  centroid: [-7.0, 0.5]
  rotation_deg: 0.0
  edge_length_m: 3.0
  antenna_offsets_deg: [30.0, -30.0]
  waypoints:
  - [-8.5, 1.366025]
  - [-5.5, 1.366025]
  - [-7.0, -1.232051]
- id: robot2
  shape: sq
  centroid: [-3.5, 5.0]
  rotation_deg: 0.0
  edge_length_m: 2.5
  antenna_offsets_deg: [45.0, -45.0]
  waypoints:
  - [-4.75, 6.25]
  - [-2.25, 6.25]
  - [-2.25, 3.75]
  - [-4.75, 3.75]
- id: robot3
  shape: hex
  centroid: [-3.5, 0.5]
  rotation_deg: 30.0
  edge_length_m: 1.6
  antenna_offsets_deg: [60.0, -60.0]
  waypoints:
  - [-4.885641, 1.3]
  - [-3.5, 2.1]
  - [-2.114359, 1.3]
  - [-2.114359, -0.3]
  - [-3.5, -1.1]
  - [-4.885641, -0.3]
seed: null
search: {method: hand-placed, script: benchmarks/make_partial_plans.py, placement: 'west wing: all four
    robots against the west wall; the east half is uncovered'}
